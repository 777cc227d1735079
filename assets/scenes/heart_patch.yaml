# A patch of beating-heart surface: a curved slab (cap of an ellipsoid) fixed at its base, with a
# grid of tracked surface points. Soft-tissue stiffness; units: mm, MPa, Hz.
name: heart_patch
kind: heart_patch
material:
  E: 0.1           # MPa: passive myocardium is of order 10-100 kPa
  nu: 0.45         # nearly incompressible tissue
geometry:
  length: 80       # mm, extent along x
  width: 60        # mm, extent along y
  thickness: 12    # mm, slab thickness
  dome_height: 15  # mm, rise of the top surface at the centre
  tracked_spacing: 10  # mm, grid of tracked surface points
mesh:
  order: 1
  edge_length: 4.0
  radius_edge_ratio: 1.5
  refine: 0
  indenter_radius: 2.0
rig: ../rigs/default.yaml
rates:
  camera: 30
  fem: 30
  haptic: 1000

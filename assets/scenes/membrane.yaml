# The paper's membrane experiment (section 5.1): an epichlorohydrin rubber disc, clamped at its
# rim, with 31 fiducial dots, watched by a stereo rig about 250 mm away. Units: mm, MPa, Hz.
name: membrane
kind: membrane
material:
  E: 27.2          # Young's modulus, MPa (paper 5.1)
  nu: 0.45         # Poisson's ratio (paper 5.1)
geometry:
  radius: 39       # a, mm (paper 5.1)
  thickness: 1.6   # t, mm: not given in the paper, an assumption (DESIGN.md)
  rim_nodes: 16    # fixed boundary nodes of the paper's 47-node surface (paper 4.2)
  dots:            # grid points strictly inside the disc: the paper's 31 dots
    pitch_x: 15    # mm, horizontal spacing (paper 5.1)
    pitch_y: 10    # mm, vertical spacing (paper 5.1)
    # points: [[0, 0], [15, 0]]   # or an explicit list of dot centres (mm), in dot-id order
mesh:
  order: 2                # 1: 4-node, 2: 10-node tetrahedra (4-node ones lock in thin-plate bending)
  edge_length: 3.0        # mm, target edge length on the top face
  radius_edge_ratio: 1.5  # TetGen quality bound (-q)
  refine: 0               # each level halves edge_length
  indenter_radius: 1.5    # mm, tip patch under the indenter (node set "indenter")
rig: ../rigs/default.yaml # stereo rig (OpenCV YAML), relative to this file
rates:
  camera: 30       # Hz, vision (paper: 30; at least 20)
  fem: 30          # Hz, full FEM solve
  haptic: 1000     # Hz, force loop (paper: 1000; at least 500)

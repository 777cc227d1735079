// apps/reference/deck.cpp
#include "apps/reference/deck.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <sstream>

namespace beatsim::reference {
namespace {

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

// CalculiX reads at most 16 entries per data line.
template <class Ids>
void write_ids(std::ostringstream& out, const Ids& ids, int first_line_room) {
  int room = first_line_room;
  std::size_t n = 0;
  for (int id : ids) {
    if (room == 0) {
      out << "\n";
      room = 16;
    }
    out << id + 1 << (++n < ids.size() ? "," : "");
    --room;
  }
  out << "\n";
}

void write_set(std::ostringstream& out, const char* name, const std::vector<int>& ids) {
  out << "*NSET, NSET=" << name << "\n";
  write_ids(out, ids, 16);
}

}  // namespace

std::vector<double> output_times(const ReferenceProblem& p) {
  std::vector<double> t;
  for (double level : p.levels)
    if (level > 0) t.push_back(level / p.levels.back());
  return t;
}

namespace {

void write_header(std::ostringstream& out, const ReferenceProblem& p, const HalfDiscMesh& m) {
  out << "** beatsim reference deck (CalculiX): " << describe(p) << "\n"
      << "** Half-disc model: local frame with the load point at (" << num(m.r0)
      << ", 0), symmetry plane y = 0; world = local rotated by " << num(m.phi) << " rad about z.\n";
}

// Nodes, elements (wedges numbered after the hexes) and the node sets.
void write_mesh(std::ostringstream& out, const HalfDiscMesh& m) {
  out << "*NODE, NSET=NALL\n";
  for (Eigen::Index n = 0; n < m.nodes.rows(); ++n)
    out << n + 1 << ", " << num(m.nodes(n, 0)) << ", " << num(m.nodes(n, 1)) << ", " << num(m.nodes(n, 2))
        << "\n";
  // C3D20R: reduced integration, the usual choice for bending-dominated solids.
  out << "*ELEMENT, TYPE=C3D20R, ELSET=EHEX\n";
  for (std::size_t e = 0; e < m.hexes.size(); ++e) {
    out << e + 1 << ", ";
    write_ids(out, m.hexes[e], 15);
  }
  const std::size_t wedge0 = m.hexes.size() + 1;
  out << "*ELEMENT, TYPE=C3D15, ELSET=EWEDGE\n";
  for (std::size_t e = 0; e < m.wedges.size(); ++e) {
    out << wedge0 + e << ", ";
    write_ids(out, m.wedges[e], 15);
  }
  write_set(out, kRimSet, m.rim);
  write_set(out, "SYM", m.symmetry);
  write_set(out, kTipSet, m.footprint);
}

void write_material(std::ostringstream& out, const ReferenceProblem& p) {
  out << "*MATERIAL, NAME=RUBBER\n";
  const double E = p.membrane.E, nu = p.membrane.nu;
  if (p.material == Material::neo_hookean) {
    // Abaqus/CalculiX: U = C10 (I1bar - 3) + (J - 1)^2 / D1, mu = 2 C10, K = 2 / D1.
    const double mu = E / (2 * (1 + nu)), K = E / (3 * (1 - 2 * nu));
    out << "*HYPERELASTIC, NEO HOOKE\n" << num(mu / 2) << ", " << num(2 / K) << "\n";
  } else {
    out << "*ELASTIC\n" << num(E) << ", " << num(nu) << "\n";
  }
  out << "*SOLID SECTION, ELSET=EHEX, MATERIAL=RUBBER\n*SOLID SECTION, ELSET=EWEDGE, MATERIAL=RUBBER\n";
}

// The clamped rim, the symmetry plane and (rigid tip) the footprint held in-plane.
void write_fixed_boundary(std::ostringstream& out, const ReferenceProblem& p) {
  out << "*BOUNDARY\n" << kRimSet << ", 1, 3, 0.\nSYM, 2, 2, 0.\n";
  if (p.load == Load::rigid_tip) out << kTipSet << ", 1, 2, 0.\n";
}

// The output time points (nonlinear) and the step's opening with its increment control.
void write_step_start(std::ostringstream& out, const ReferenceProblem& p) {
  const std::vector<double> times = output_times(p);
  if (p.nonlinear) {
    out << "*TIME POINTS, NAME=OUT\n";
    for (std::size_t i = 0; i < times.size(); ++i)
      out << num(times[i]) << (i + 1 < times.size() ? ",\n" : "\n");
    // Load continuation: at most a tenth of the load per increment, cut back as CalculiX needs.
    const double first = std::min(0.05, times.front());
    out << "*STEP, NLGEOM, INC=1000\n*STATIC\n" << num(first) << ", 1., 1e-6, 0.1\n";
  } else {
    out << "*STEP\n*STATIC\n";
  }
}

void write_load(std::ostringstream& out, const ReferenceProblem& p, const HalfDiscMesh& m) {
  const double level = p.levels.back();
  if (p.load == Load::rigid_tip) {
    out << "*BOUNDARY\n" << kTipSet << ", 3, 3, " << num(-level) << "\n";
    return;
  }
  // Uniform pressure on the top faces (face 2 of C3D20 and C3D15) of the footprint, the
  // footprint's polygonal area being what the elements cover.
  const std::size_t wedge0 = m.hexes.size() + 1;
  const double pressure = level / (std::numbers::pi * p.tip_radius * p.tip_radius);
  out << "*DLOAD\n";
  for (int e : m.footprint_hexes) out << e + 1 << ", P2, " << num(pressure) << "\n";
  for (int e : m.footprint_wedges)
    out << wedge0 + static_cast<std::size_t>(e) << ", P2, " << num(pressure) << "\n";
}

void write_outputs(std::ostringstream& out, const ReferenceProblem& p) {
  const std::string when = p.nonlinear ? ", TIME POINTS=OUT" : "";
  out << "*NODE PRINT, NSET=" << kTipSet << ", TOTALS=ONLY" << when << "\nRF\n";
  out << "*NODE PRINT, NSET=" << kRimSet << ", TOTALS=ONLY" << when << "\nRF\n";
  out << "*NODE PRINT, NSET=" << kAllSet << when << "\nU\n";
  out << "*END STEP\n";
}

}  // namespace

std::string write_deck(const ReferenceProblem& p, const HalfDiscMesh& m) {
  std::ostringstream out;
  write_header(out, p, m);
  write_mesh(out, m);
  write_material(out, p);
  write_fixed_boundary(out, p);
  write_step_start(out, p);
  write_load(out, p, m);
  write_outputs(out, p);
  return out.str();
}

}  // namespace beatsim::reference

// apps/reference/deck.hpp
// The CalculiX input deck of a reference problem on its half-disc mesh (Abaqus-style keywords:
// *NODE, *ELEMENT TYPE=C3D20R / C3D15, *MATERIAL with *ELASTIC or *HYPERELASTIC NEO HOOKE,
// *BOUNDARY, *STEP [NLGEOM], *STATIC, *NODE PRINT). The text is deterministic: the same problem
// gives the same bytes, so its hash keys the cache and the shipped results.
#pragma once

#include <string>
#include <vector>

#include "apps/reference/half_disc_mesh.hpp"
#include "apps/reference/problem.hpp"

namespace beatsim::reference {

// Output sets the deck prints (CalculiX upper-cases set names): reaction totals of TIP (the
// footprint) and RIM, displacements of every node (NALL) at each output time.
inline constexpr const char* kTipSet = "TIP";
inline constexpr const char* kRimSet = "RIM";
inline constexpr const char* kAllSet = "NALL";

// Output times of the step (step time 0..1 ramps the load to the largest level): the positive
// levels divided by the largest. A linear deck solves the largest level once.
std::vector<double> output_times(const ReferenceProblem& problem);

std::string write_deck(const ReferenceProblem& problem, const HalfDiscMesh& mesh);

}  // namespace beatsim::reference

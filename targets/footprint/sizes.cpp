// sizes.cpp: compiled (not linked) by tools/footprint with the cortex_m7
// profile; the sizes are read back from the object's .rodata.
#include "sarrt/rt.hpp"

#define SARRT_SIZE(name, expr) extern "C" __attribute__((used)) const unsigned sz_##name = sizeof(expr);
SARRT_SIZE(Workspace, sarrt::Workspace)
SARRT_SIZE(GmrfTable, sarrt::GmrfTable)
SARRT_SIZE(LaplaceModel_x2, sarrt::Workspace::model)
SARRT_SIZE(PartData_x2, sarrt::Workspace::data)
SARRT_SIZE(PartPosterior_x2, sarrt::Workspace::post)
SARRT_SIZE(PlannerState, sarrt::PlannerState)
SARRT_SIZE(PlannerState_nodes, sarrt::PlannerState::nodes)
SARRT_SIZE(scratch_union, sarrt::Workspace::scratch)
SARRT_SIZE(LaplaceScratch, sarrt::LaplaceScratch)
SARRT_SIZE(LaplaceScratch_V, sarrt::LaplaceScratch::V)
SARRT_SIZE(PackScratch, sarrt::PackScratch)
SARRT_SIZE(mu_explored, sarrt::Workspace::mu) 
extern "C" __attribute__((used)) const unsigned cfg_MaxCells = sarrt::kMaxCells;
extern "C" __attribute__((used)) const unsigned cfg_MaxNnzL = sarrt::kMaxNnzL;
extern "C" __attribute__((used)) const unsigned cfg_MaxNodes = sarrt::kMaxNodes;

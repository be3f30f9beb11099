/* sarrt.h: plain C API over the runtime (rt.hpp), for C firmware.
 *
 * The caller owns the workspace memory: sarrt_workspace_size() bytes,
 * aligned to sarrt_workspace_align(), typically a static array. No call
 * allocates, blocks past its budget or fails silently; every call returns a
 * status code (0 = ok, values of sarrt::Status) and changes nothing on
 * failure. Deterministic with iteration budgets only (deadline_ns = 0).
 */
#ifndef SARRT_H
#define SARRT_H
#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

enum {
  SARRT_OK = 0,
  SARRT_INVALID_ARGUMENT = 1,
  SARRT_OUT_OF_RANGE = 2,
  SARRT_ALREADY_EXPLORED = 3,
  SARRT_BAD_MAGIC = 10,
  SARRT_BAD_VERSION = 11,
  SARRT_BAD_CHECKSUM = 12,
  SARRT_CORRUPT_PACK = 13,
  SARRT_MISALIGNED = 14,
  SARRT_CAPACITY = 15,
  SARRT_NOT_POSITIVE_DEFINITE = 20,
  SARRT_NO_PROGRESS = 21,
  SARRT_NOT_INITIALIZED = 30,
  SARRT_NO_UNEXPLORED = 31
};

/* Strategies of sarrt_options.strategy. */
enum { SARRT_MCTS = 0, SARRT_MCTS_JUMP = 1, SARRT_GREEDY = 2, SARRT_LAWNMOWER = 3 };
/* Action kinds of sarrt_action.kind. */
enum { SARRT_EXPLORE = 0, SARRT_FLY_THROUGH = 1, SARRT_JUMP = 2 };

typedef struct sarrt_options {
  int32_t strategy;   /* SARRT_MCTS_JUMP by default */
  int32_t horizon;    /* actions per plan, 1..20 */
  double exploration; /* UCT constant */
  uint64_t seed;
} sarrt_options;

typedef struct sarrt_action {
  int32_t cell;         /* target cell j*nx + i */
  int32_t kind;         /* SARRT_EXPLORE, SARRT_FLY_THROUGH, SARRT_JUMP */
  double expected_cost; /* of the whole plan (person-minutes) */
  int64_t iterations;   /* planner iterations run */
} sarrt_action;

/* Monotonic nanoseconds; may be NULL when only iteration budgets are used. */
typedef uint64_t (*sarrt_clock_fn)(void* ctx);

size_t sarrt_workspace_size(void);
size_t sarrt_workspace_align(void);
/* Fills *opt with the defaults (MCTSJump, horizon 20, seed 1). */
void sarrt_default_options(sarrt_options* opt);
/* Static name of a status code; never NULL. */
const char* sarrt_status_name(int status);

/* mem: sarrt_workspace_size() bytes aligned to sarrt_workspace_align().
 * pack: 8-byte aligned, must outlive the workspace. opt may be NULL. */
int sarrt_init(void* mem, size_t mem_size, const void* pack, size_t pack_len, const sarrt_options* opt);
int sarrt_observe(void* ws, int32_t cell, double detected, double injured);
int sarrt_move_to(void* ws, int32_t cell);
int sarrt_update(void* ws, int64_t max_iterations, uint64_t deadline_ns, sarrt_clock_fn clock, void* clock_ctx);
int sarrt_plan(void* ws, int64_t max_iterations, uint64_t deadline_ns, sarrt_clock_fn clock, void* clock_ctx,
               sarrt_action* out);
/* Pack scrub (sarrt/scrub.hpp): advances the CRC pass over the pack by at
 * most max_bytes bytes (0: only reports). SARRT_OK while every completed
 * pass matched; SARRT_CORRUPT_PACK once one did not, or once update/plan
 * found the pack changed: from then on observe, move_to, update and plan
 * return SARRT_CORRUPT_PACK and the last belief stays readable, until a
 * successful sarrt_init. passes (may be NULL) receives the number of clean
 * passes completed since init. */
int sarrt_verify_pack(void* ws, size_t max_bytes, uint32_t* passes);
/* Number of lattice cells, or -1 if not initialized. */
int32_t sarrt_num_cells(const void* ws);
/* mu_c of cell (MODEL.md 5); NaN for a bad cell or an uninitialized workspace. */
double sarrt_belief(const void* ws, int32_t cell);

#ifdef __cplusplus
}
#endif
#endif /* SARRT_H */

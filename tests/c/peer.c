/* A C peer of slipnav written from interfaces/include/slipnav.h and
 * slipnav_checksum.h alone (tests/c_peer.rs compiles and runs it):
 *
 *   peer map FILE SEQ [corrupt]  writes a full map message, SlipnavMapHeader
 *                                then its elevations, stamped now, with a
 *                                valid checksum (or one bit off), and prints
 *                                the map's digest in hex;
 *   peer plan FILE DIGEST        reads a plan message, SlipnavPlanHeader then
 *                                its waypoints, checks it and prints it; exit
 *                                status 0 only when it is a valid plan on the
 *                                map of digest DIGEST.
 *
 * The bytes are the messages' shared-memory bytes: the test carries them over
 * iceoryx2 under the header's type names, sizes and alignments, as iceoryx2's
 * C bindings would. */
#define _POSIX_C_SOURCE 200809L
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "slipnav.h"
#include "slipnav_checksum.h"

#define ROWS 40
#define COLS 40
#define RESOLUTION_M 0.1

static int write_map(const char *path, uint64_t seq, int corrupt) {
  static float z[ROWS * COLS];
  for (int row = 0; row < ROWS; row++) {
    for (int col = 0; col < COLS; col++) {
      /* A gentle tilt: 1 cm per metre east, 0.5 cm per metre north. */
      double x = (col + 0.5) * RESOLUTION_M, y = (row + 0.5) * RESOLUTION_M;
      z[row * COLS + col] = (float)(0.01 * x + 0.005 * y);
    }
  }
  struct timespec now;
  if (clock_gettime(CLOCK_MONOTONIC, &now) != 0) return 1;
  SlipnavMapHeader header;
  memset(&header, 0, sizeof header);
  header.stamp.version = SLIPNAV_WIRE_VERSION;
  header.stamp.seq = seq;
  header.stamp.monotonic_ns = (uint64_t)now.tv_sec * 1000000000u + (uint64_t)now.tv_nsec;
  header.stamp.sim_time_s = SLIPNAV_NO_SIM_TIME;
  header.kind = SLIPNAV_MAP_KIND_FULL;
  header.rows = header.map_rows = ROWS;
  header.cols = header.map_cols = COLS;
  header.resolution_m = RESOLUTION_M;
  header.checksum = slipnav_map_checksum(&header, z, ROWS * COLS) ^ (corrupt ? 1u : 0u);
  FILE *out = fopen(path, "wb");
  if (out == NULL) return 1;
  int ok = fwrite(&header, sizeof header, 1, out) == 1 && fwrite(z, sizeof z, 1, out) == 1;
  ok &= fclose(out) == 0;
  printf("%016" PRIx64 "\n", slipnav_map_digest(z, ROWS * COLS));
  return ok ? 0 : 1;
}

static int read_plan(const char *path, uint64_t digest) {
  FILE *in = fopen(path, "rb");
  if (in == NULL) return 1;
  SlipnavPlanHeader plan;
  if (fread(&plan, sizeof plan, 1, in) != 1) return 1;
  static SlipnavWaypoint waypoints[ROWS * COLS];
  size_t count = fread(waypoints, sizeof waypoints[0], ROWS * COLS, in);
  fclose(in);
  if (plan.stamp.version != SLIPNAV_WIRE_VERSION) {
    printf("wire version %u, not %u\n", plan.stamp.version, SLIPNAV_WIRE_VERSION);
    return 1;
  }
  if (!(plan.status & SLIPNAV_PLAN_VALID) || plan.waypoint_count != count || count < 2) {
    printf("not a valid plan: status 0x%x, %u waypoints announced, %zu came\n", plan.status,
           plan.waypoint_count, count);
    return 1;
  }
  if (plan.map_digest != digest) {
    printf("planned on another map: digest %016" PRIx64 ", sent %016" PRIx64 "\n", plan.map_digest,
           digest);
    return 1;
  }
  if (plan.refused_goal_reason != SLIPNAV_REFUSED_GOAL_NONE) {
    printf("a goal was refused: reason %u\n", plan.refused_goal_reason);
    return 1;
  }
  const SlipnavWaypoint *first = &waypoints[0], *last = &waypoints[count - 1];
  printf("plan %" PRIu64 ": status 0x%x, %zu waypoints from (%.2f, %.2f) to (%.2f, %.2f) m, goal (%.2f, %.2f) m, "
         "length %.2f m, on the map sent (digest %016" PRIx64 ")\n",
         plan.stamp.seq, plan.status, count, first->x_m, first->y_m, last->x_m, last->y_m, plan.goal_x_m,
         plan.goal_y_m, plan.length_m, plan.map_digest);
  return 0;
}

int main(int argc, char **argv) {
  if (argc >= 4 && strcmp(argv[1], "map") == 0) {
    int corrupt = argc >= 5 && strcmp(argv[4], "corrupt") == 0;
    return write_map(argv[2], strtoull(argv[3], NULL, 10), corrupt);
  }
  if (argc == 4 && strcmp(argv[1], "plan") == 0) {
    return read_plan(argv[2], strtoull(argv[3], NULL, 16));
  }
  fprintf(stderr, "usage: peer map FILE SEQ [corrupt] | peer plan FILE DIGEST\n");
  return 2;
}

/* slipnav's map checksum and map digest for C and C++ peers, header-only:
 * what SlipnavMapHeader.checksum must hold for the planner to take a map,
 * and what SlipnavPlanHeader.map_digest says of the planner's map. The
 * algorithms are given in slipnav.h beside this file (the comments of those
 * two fields); interfaces/tests/c_header.rs checks these functions against
 * the Rust ones (slipnav_interfaces::map_checksum, cell_digest, map_digest). */

#ifndef SLIPNAV_CHECKSUM_H
#define SLIPNAV_CHECKSUM_H

#include <stddef.h>
#include <stdint.h>
#include <string.h>

#include "slipnav.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The IEEE 754 bit pattern of an elevation. */
static inline uint32_t slipnav_f32_bits(float z) {
  uint32_t bits;
  memcpy(&bits, &z, sizeof bits);
  return bits;
}

/* One step of the checksum: a 32-bit word XORed in whole, then multiplied. */
static inline uint64_t slipnav_checksum_word(uint64_t hash, uint32_t word) {
  return (hash ^ (uint64_t)word) * (uint64_t)SLIPNAV_MAP_CHECKSUM_PRIME;
}

/* SlipnavMapHeader.checksum of `header`'s geometry and the `count`
 * elevations of its payload (rows * cols, row-major). */
static inline uint64_t slipnav_map_checksum(const SlipnavMapHeader *header, const float *elevations_m,
                                            size_t count) {
  const uint32_t geometry[7] = {header->kind,  header->origin_row, header->origin_col, header->rows,
                                header->cols,  header->map_rows,   header->map_cols};
  uint64_t hash = (uint64_t)SLIPNAV_MAP_CHECKSUM_OFFSET;
  for (size_t i = 0; i < 7; i++) {
    hash = slipnav_checksum_word(hash, geometry[i]);
  }
  for (size_t i = 0; i < count; i++) {
    hash = slipnav_checksum_word(hash, slipnav_f32_bits(elevations_m[i]));
  }
  return hash;
}

/* The digest of map cell `index` (row-major over the whole map) holding `z`. */
static inline uint64_t slipnav_cell_digest(uint64_t index, float z) {
  uint64_t x = (index * (uint64_t)SLIPNAV_CELL_DIGEST_MULTIPLIER) ^ (uint64_t)slipnav_f32_bits(z);
  x = (x ^ (x >> 30)) * (uint64_t)SLIPNAV_CELL_DIGEST_MIX_1;
  x = (x ^ (x >> 27)) * (uint64_t)SLIPNAV_CELL_DIGEST_MIX_2;
  return x ^ (x >> 31);
}

/* SlipnavPlanHeader.map_digest of a whole map of `count` elevations
 * (map_rows * map_cols, row-major): the wrapping sum of its cells' digests. */
static inline uint64_t slipnav_map_digest(const float *elevations_m, size_t count) {
  uint64_t sum = 0;
  for (size_t i = 0; i < count; i++) {
    sum += slipnav_cell_digest((uint64_t)i, elevations_m[i]);
  }
  return sum;
}

#ifdef __cplusplus
}
#endif

#endif /* SLIPNAV_CHECKSUM_H */

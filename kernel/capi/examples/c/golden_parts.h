/*
 * Parts of the golden workload of method 8 (spec-tests/golden) driven from C through the
 * public C API: the RNG streams, and every photon and eye walk of the workload (on the
 * half-space through the C callbacks of planes.c, on the wedge through the built-in
 * surface), with the tally written in C. Each part hashes exactly what the Rust part of
 * the same name hashes, so its FNV-1a hash must equal sss_golden's.
 */
#ifndef SSS_EXAMPLE_GOLDEN_PARTS_H
#define SSS_EXAMPLE_GOLDEN_PARTS_H

#include <stddef.h>
#include <stdint.h>

/* 64-bit FNV-1a over little-endian bit patterns, NaNs canonicalised and counted. */
typedef struct GoldenHasher {
    uint64_t state;
    uint32_t values;
    uint32_t nans;
    /* Calls into the C API that returned a status other than SSS_OK (there should be
     * none; not part of the hash). */
    uint32_t failures;
} GoldenHasher;

void golden_hasher_init(GoldenHasher *h);
void golden_hash_bytes(GoldenHasher *h, const uint8_t *bytes, size_t n);
void golden_hash_u64(GoldenHasher *h, uint64_t x);

/* A part driven from C: its name in the workload and the function that hashes it. */
typedef struct GoldenCPart {
    const char *name;
    void (*run)(GoldenHasher *h);
} GoldenCPart;

extern const GoldenCPart GOLDEN_C_PARTS[];
extern const size_t GOLDEN_C_PART_COUNT;

/* The C part called `name`, or NULL if the workload's part of that name is not driven
 * from C. */
const GoldenCPart *golden_c_part(const char *name);

#endif

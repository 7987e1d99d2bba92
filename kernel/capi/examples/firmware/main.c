/*
 * The golden workload of method 8 on a Cortex-M4F, from C: the parts that
 * examples/c/golden_parts.c drives through the public C API (the streams and every photon
 * and eye walk, with the half-space's surface callbacks and the tally written in C) run
 * here in C; the sampler and table parts run in the library (sss_golden_run_part, feature
 * `golden`, with SSS_GOLDEN defined). The report is the one every platform prints: the
 * golden hash on the first line, then `part NAME HASH values N nans K`. On stderr: who ran
 * each part and the stack it took, the peak stack, and the calls into the C API that
 * failed (there must be none).
 *
 * Without SSS_GOLDEN (a library without the `golden` feature) it runs the C parts alone
 * and prints `c-api-only` in place of the hash: the firmware of a program that uses the C
 * API and nothing else, for its flash figure.
 */
#include <inttypes.h>
#include <stdio.h>
#include <string.h>

#include "golden_parts.h"
#include "sss.h"
#include "stack.h"

enum { NAME_LEN = 32 };

static void hex64(char *out, uint64_t x) {
    for (int i = 0; i < 16; i++) out[i] = "0123456789abcdef"[(x >> (60 - 4 * i)) & 0xf];
    out[16] = 0;
}

int main(void) {
    if (sss_abi_version() >> 16 != SSS_ABI_VERSION >> 16) {
        fputs("firmware: library and header ABI versions differ\n", stderr);
        return 1;
    }
    enum { MAX_PARTS = 32 };
#if defined(SSS_GOLDEN)
    uint32_t count = sss_golden_part_count();
#else
    uint32_t count = (uint32_t)GOLDEN_C_PART_COUNT;
#endif
    if (count > MAX_PARTS) return 1;
    static char names[MAX_PARTS][NAME_LEN];
    static uint64_t hashes[MAX_PARTS];
    static uint32_t values[MAX_PARTS], nans[MAX_PARTS];
    uint32_t failures = 0, from_c = 0;
    size_t peak = 0;
    for (uint32_t i = 0; i < count; i++) {
#if defined(SSS_GOLDEN)
        sss_golden_part_name(i, names[i], NAME_LEN);
#else
        strncpy(names[i], GOLDEN_C_PARTS[i].name, NAME_LEN - 1);
#endif
        const GoldenCPart *c = golden_c_part(names[i]);
        stack_paint(stack_pointer() - STACK_MARGIN);
        if (c) {
            GoldenHasher h;
            golden_hasher_init(&h);
            c->run(&h);
            hashes[i] = h.state;
            values[i] = h.values;
            nans[i] = h.nans;
            failures += h.failures;
            from_c++;
        } else {
#if defined(SSS_GOLDEN)
            SssGoldenPart part;
            if (sss_golden_run_part(i, &part) != SSS_OK) failures++;
            hashes[i] = part.hash;
            values[i] = part.values;
            nans[i] = part.nans;
#endif
        }
        size_t used = stack_used();
        if (used > peak) peak = used;
        fprintf(stderr, "part %s by %s stack %lu\n", names[i], c ? "c" : "rust",
                (unsigned long)used);
    }
    /* The golden hash: FNV-1a over each part's name and hash, in order. */
    GoldenHasher total;
    golden_hasher_init(&total);
    for (uint32_t i = 0; i < count; i++) {
        golden_hash_bytes(&total, (const uint8_t *)names[i], strlen(names[i]));
        golden_hash_u64(&total, hashes[i]);
    }
    char hex[17];
    hex64(hex, total.state);
#if defined(SSS_GOLDEN)
    printf("%s\n", hex);
#else
    printf("c-api-only\n");
#endif
    for (uint32_t i = 0; i < count; i++) {
        hex64(hex, hashes[i]);
        printf("part %s %s values %lu nans %lu\n", names[i], hex, (unsigned long)values[i],
               (unsigned long)nans[i]);
    }
    fflush(stdout);
    fprintf(stderr, "parts %lu, driven from C %lu; C API failures %lu\n", (unsigned long)count,
            (unsigned long)from_c, (unsigned long)failures);
    fprintf(stderr, "peak stack %lu bytes of %lu\n", (unsigned long)peak,
            (unsigned long)stack_size());
    return failures != 0;
}

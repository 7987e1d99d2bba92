#include <stdio.h>

#include "sss.h"

/* Diffuse reflectance: Monte Carlo exits plus the corrected dipole's share of each switch. */
typedef struct { const SssMedium *medium; double total; } Reflectance;

static void on_exit(void *user, SssVec3 point, SssVec3 direction, float weight) {
    (void)point, (void)direction;
    ((Reflectance *)user)->total += weight;
}

static void on_switch(void *user, const SssIsotropicSource *source) {
    Reflectance *r = user;
    SssDipolePair pair;
    double total = 0.0;
    if (sss_dipole_corrected(r->medium, source->depth, &pair) == SSS_OK &&
        sss_pair_total(&pair, &total) == SSS_OK)
        r->total += source->weight * total;
}

int main(void) {
    SssMedium medium;
    SssMediumError error;
    char message[160];
    if (sss_medium_new(0.01f, 0.99f, 0.0f, 1.0f, &medium, &error) != SSS_OK) { /* σa σs g η */
        sss_medium_error_message(&error, message, sizeof message);
        return fprintf(stderr, "%s\n", message), 1;
    }
    SssSurface surface = {.size = sizeof surface, .kind = SSS_SURFACE_HALF_SPACE};
    SssWalkConfig config;
    SssPathStart start;
    sss_walk_config_default(SSS_METHOD_HYBRID_PAPER, &config);
    sss_pencil_beam(medium.eta, &start, NULL);
    Reflectance r = {&medium, 0.0};
    SssTally tally = {.size = sizeof tally, .user = &r, .on_exit = on_exit, .on_switch = on_switch};
    const int photons = 20000;
    for (int i = 0; i < photons; i++) {
        SssStream stream; /* photon i draws from stream i of seed 1 */
        SssWalkSummary summary;
        sss_stream_init(1, (uint64_t)i, &stream);
        sss_photon_walk(&medium, &surface, &config, &start, &tally, &stream, &summary);
    }
    double dipole = 0.0;
    sss_dipole_rd_total(&medium, &dipole);
    printf("hybrid %.4f, Jensen dipole %.4f\n", r.total / photons, dipole);
    return 0;
}

/* Synthetic experiments: the measured speeds a user would bring to
 * `sidewind terrain fit`, made from a terrain whose constants are known, so
 * that a fit can be checked against the truth (issue 14).  Generates
 * designs/experiments-synthetic.csv from designs/terrains/synthetic-truth.yaml;
 * it uses the public C API only (sidewind/sidewind.h).
 *
 *   cc experiments_synth.c $(pkg-config --cflags --libs sidewind) -lm -o experiments_synth
 *   ./experiments_synth designs/terrains/synthetic-truth.yaml 14 1 > designs/experiments-synthetic.csv
 *
 * usage: experiments_synth TRUTH.yaml SEED NOISE_SCALE
 *
 * The conditions, all on the embedded default design (the paper's robot):
 * slopes 0, 7.5, 15, 22.5, 30 deg at 1.5 rev/s, and motor speeds 0.5, 0.75,
 * 1, 2, 2.5, 3, 3.5 rev/s at 15 deg: 12 rows.  Each row stands for 5 trials
 * with a standard deviation sd = 0.3 mm/s + 0.08 v (v the model's speed), so
 * its mean is v + NOISE_SCALE * N(0, sd / sqrt(5)).  NOISE_SCALE 1 is the
 * shipped noise, 0 gives the model's values exactly.  A row the model calls
 * stuck is written as measured stuck: speed 0, sd 0, no noise.
 *
 * The Gaussian numbers come from splitmix64 and Box-Muller here, not from
 * rand(), whose sequence differs between C libraries; one is drawn for every
 * row, stuck or not, so a row's noise does not depend on the others'.
 * Values are printed to 4 decimals (mm/s, deg, rev/s); a platform's libm may
 * differ in the last bit of log/cos, which moves a printed value by at most
 * one unit of the last digit.
 *
 * Output: CSV on stdout with the columns sw_experiments_load reads (design
 * empty = the embedded default), after '#' comment lines that say it is
 * synthetic.  Exit 0, 1 when a row has no steady state or the terrain does
 * not load, 2 on bad arguments. */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

#include <sidewind/sidewind.h>

#define TRIALS 5

/* splitmix64 (Steele, Lea, Flood 2014): the state advances by the golden
 * gamma, the output is a 64-bit finaliser of it */
static uint64_t splitmix64(uint64_t *s)
{
    uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

/* uniform in (0, 1]: 53 random bits, never 0 (log below) */
static double uniform01(uint64_t *s) { return ((double)(splitmix64(s) >> 11) + 1.0) * (1.0 / 9007199254740992.0); }

/* a standard normal number by Box-Muller (the cosine branch only) */
static double gaussian(uint64_t *s)
{
    const double two_pi = 6.283185307179586476925;
    double u1 = uniform01(s), u2 = uniform01(s);
    return sqrt(-2.0 * log(u1)) * cos(two_pi * u2);
}

static int parse_number(const char *s, double *out)
{
    char *end;
    errno = 0;
    *out = strtod(s, &end);
    return end == s || *end || errno || !isfinite(*out);
}

int main(int argc, char **argv)
{
    double seed_d, noise;
    if (argc != 4 || parse_number(argv[2], &seed_d) || seed_d < 0 || seed_d != floor(seed_d) ||
        seed_d > 9007199254740992.0 || parse_number(argv[3], &noise) || noise < 0) {
        fprintf(stderr, "usage: experiments_synth TRUTH.yaml SEED NOISE_SCALE\n"
                        "  SEED an integer >= 0, NOISE_SCALE >= 0 (1: the shipped noise, 0: exact model values)\n");
        return 2;
    }
    sw_terrain truth;
    if (sw_terrain_load(&truth, argv[1])) {
        fprintf(stderr, "experiments_synth: %s\n", sw_errmsg());
        return 1;
    }
    static const double slopes[] = {0, 7.5, 15, 22.5, 30};     /* deg, at 1.5 rev/s */
    static const double rps[] = {0.5, 0.75, 1.0, 2.0, 2.5, 3.0, 3.5}; /* rev/s, at 15 deg */
    enum { N_SLOPES = sizeof slopes / sizeof slopes[0], N_RPS = sizeof rps / sizeof rps[0] };

    printf("# SYNTHETIC data, not a measurement: the model's speeds on a terrain with known constants plus\n"
           "# seeded Gaussian noise of the mean of %d trials (sd = 0.3 mm/s + 0.08 v).\n"
           "# Made by examples/experiments_synth.c from %s (terrain '%s')\n"
           "# with seed %.0f and noise scale %g, on the embedded default design; stuck rows carry no noise.\n"
           "# Regenerate, from the source tree after cmake --build build --target example_experiments_synth:\n"
           "#   build/tests/example_experiments_synth %s %.0f %g > designs/experiments-synthetic.csv\n",
           TRIALS, argv[1], truth.name, seed_d, noise, argv[1], seed_d, noise);
    printf("design,slope_deg,motor_rps,speed_mm_s,sd_mm_s,trials,stuck\n");

    uint64_t state = (uint64_t)seed_d;
    sw_model_options opt = SW_MODEL_OPTIONS_INIT;
    for (int i = 0; i < N_SLOPES + N_RPS; i++) {
        double slope = i < N_SLOPES ? slopes[i] : 15.0;
        double motor = i < N_SLOPES ? 1.5 : rps[i - N_SLOPES];
        double z = gaussian(&state); /* drawn for every row, used by the moving ones */
        sw_design d;
        sw_design_default(&d);
        sw_steady_result r;
        if (sw_design_set(&d, "anchor.slope_deg", slope) || sw_design_set(&d, "motor.speed_rps", motor) ||
            sw_design_validate(&d) || sw_steady_solve(&r, &d, &truth, &opt)) {
            fprintf(stderr, "experiments_synth: %g deg, %g rev/s: %s\n", slope, motor, sw_errmsg());
            return 1;
        }
        if (r.stuck) {
            printf(",%.4f,%.4f,%.4f,%.4f,%d,true\n", slope, motor, 0.0, 0.0, TRIALS);
            continue;
        }
        double v = r.speed * 1000.0; /* mm/s */
        double sd = 0.3 + 0.08 * v;
        double mean = v + noise * z * sd / sqrt((double)TRIALS);
        printf(",%.4f,%.4f,%.4f,%.4f,%d,false\n", slope, motor, mean, sd, TRIALS);
    }
    return 0;
}

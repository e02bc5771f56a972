/* khsph_bench.c -- time the KHI case: one configuration per run.
 *
 *   khsph_bench NX THREADS PHYSICS STEPS [key=value]...
 *
 * PHYSICS: "all" (gravity and surface tension carrying Ri = 0.3 half each,
 * viscosity, XSPH) or "bare" (no gravity, no surface tension: Ri = 0).
 * Prints one CSV row: nx,threads,physics,particles,steps,seconds,
 * particle_steps_per_s,pairs_per_s,s_per_step,peak_rss_mb,bytes_per_particle,
 * then the seconds per pass (cells, density, colour, curvature, forces, xsph,
 * integrate, checks) of a second, profiled run of the same steps. */
#include <khsph.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <time.h>

static double now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

static khsph_system *make(int nx, int threads, int all, int profile, int argc, char **argv)
{
    khsph_system *s;
    if (khsph_create(&s) != KHSPH_OK)
        exit(1);
    /* the paper's scheme: every term on (alpha > 0, XSPH) */
    int rc = khsph_set(s, KHSPH_P_SCHEME, KHSPH_SCHEME_PAPER) | khsph_set(s, KHSPH_P_NX, nx) |
             khsph_set(s, KHSPH_P_THREADS, threads) | khsph_set(s, KHSPH_P_PROFILE, profile);
    if (all) {
        rc |= khsph_set_text(s, "ri_carrier", "split");
        rc |= khsph_set(s, KHSPH_P_RICHARDSON, 0.3);
    }
    for (int a = 5; a < argc; a++) {
        char key[64];
        const char *eq = strchr(argv[a], '=');
        if (!eq || eq - argv[a] >= 63) {
            fprintf(stderr, "expected key=value: %s\n", argv[a]);
            exit(2);
        }
        memcpy(key, argv[a], (size_t)(eq - argv[a]));
        key[eq - argv[a]] = 0;
        rc |= khsph_set_text(s, key, eq + 1);
    }
    if (rc || khsph_setup_khi(s) != KHSPH_OK) {
        fprintf(stderr, "set-up failed: %s\n", khsph_errmsg(s));
        exit(2);
    }
    return s;
}

int main(int argc, char **argv)
{
    if (argc < 5) {
        fprintf(stderr, "usage: khsph_bench NX THREADS all|bare STEPS [key=value]...\n");
        return 2;
    }
    int nx = atoi(argv[1]), threads = atoi(argv[2]), all = strcmp(argv[3], "all") == 0;
    long steps = atol(argv[4]);
    khsph_system *s = make(nx, threads, all, 0, argc, argv);
    size_t n;
    khsph_particle_count(s, &n);
    khsph_step(s, 2); /* warm up: first touches, thread pool */
    double t0 = now();
    if (khsph_step(s, steps) != KHSPH_OK) {
        fprintf(stderr, "run failed: %s\n", khsph_errmsg(s));
        return 1;
    }
    double wall = now() - t0, pairs;
    khsph_get_diag(s, KHSPH_DIAG_PAIRS, &pairs);
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    double rss_mb = ru.ru_maxrss / 1024.0;
    printf("%d,%d,%s,%zu,%ld,%.6f,%.6g,%.6g,%.6g,%.1f,%.0f", nx, threads, all ? "all" : "bare", n,
           steps, wall, n * (double)steps / wall, pairs * steps / wall, wall / steps, rss_mb,
           ru.ru_maxrss * 1024.0 / n);
    khsph_destroy(s);
    s = make(nx, threads, all, 1, argc, argv);
    khsph_step(s, 2 + steps);
    for (int k = 0; k < KHSPH_TIMER_COUNT_; k++) {
        double sec;
        khsph_get_timer(s, (khsph_timer)k, &sec);
        printf(",%.6f", sec);
    }
    printf("\n");
    khsph_destroy(s);
    return 0;
}

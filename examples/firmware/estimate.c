/*
 * The kernel's backward difference from C: reads one integer count per line
 * on standard input and prints `velocity window bound` per line (%.17g, so
 * that every double reads back exactly).
 *
 *     estimate R T s m < counts.txt
 *
 * R the resolution [rad], T the period [s], s the pulse threshold, m the
 * largest window (at most EC_BACKWARD_MAX_STEPS). The state is a static,
 * caller-allocated block: no heap.
 */
#include <errno.h>
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>

#include "encoder_ctrl_kernel.h"

static _Alignas(EC_BACKWARD_STATE_ALIGN) unsigned char state_mem[EC_BACKWARD_STATE_SIZE];

static int parse_double(const char *text, double *out) {
    char *end = NULL;
    errno = 0;
    *out = strtod(text, &end);
    return errno == 0 && end != text && *end == '\0';
}

static int parse_u64(const char *text, uint64_t *out) {
    char *end = NULL;
    errno = 0;
    if (text[0] == '-') {
        return 0;
    }
    *out = strtoull(text, &end, 10);
    return errno == 0 && end != text && *end == '\0';
}

int main(int argc, char **argv) {
    double resolution = 0.0, period = 0.0;
    uint64_t min_pulses = 0, max_steps = 0;
    if (argc != 5 || !parse_double(argv[1], &resolution) || !parse_double(argv[2], &period) ||
        !parse_u64(argv[3], &min_pulses) || !parse_u64(argv[4], &max_steps)) {
        fprintf(stderr, "usage: %s R T s m < counts (one integer per line)\n", argv[0]);
        return 2;
    }
    if (ec_backward_state_size() > sizeof state_mem) {
        fprintf(stderr, "estimate: the header does not match the library\n");
        return 2;
    }
    EcBackward *est = NULL;
    int32_t code = ec_backward_init(state_mem, sizeof state_mem, resolution, period, min_pulses,
                                    max_steps, &est);
    if (code != EC_OK) {
        fprintf(stderr, "estimate: %s out of range (max_steps at most %d)\n", ec_error_name(code),
                EC_BACKWARD_MAX_STEPS);
        return 2;
    }
    char line[64];
    unsigned long lineno = 0;
    while (fgets(line, sizeof line, stdin) != NULL) {
        lineno++;
        char *end = NULL;
        errno = 0;
        long long count = strtoll(line, &end, 10);
        if (errno != 0 || end == line || (*end != '\n' && *end != '\0')) {
            fprintf(stderr, "estimate: line %lu is not an integer count\n", lineno);
            return 1;
        }
        double velocity = ec_backward_update(est, (int64_t)count);
        printf("%.17g %" PRIu64 " %.17g\n", velocity, ec_backward_window(est),
               ec_backward_bound(est));
    }
    return ferror(stdin) ? 1 : 0;
}

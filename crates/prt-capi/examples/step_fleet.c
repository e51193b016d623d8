/* A traffic simulator's loop around prt-energy's C ABI: three pods on two
 * routes, first moved by the library under a simple speed controller
 * (prt_fleet_step), then by the "simulator" itself (prt_fleet_advance);
 * a bad step is refused and moves no pod; every pod's energies printed.
 *
 *   cc -I crates/prt-capi/include crates/prt-capi/examples/step_fleet.c \
 *      target/debug/libprt_capi.a -lpthread -ldl -lm -o step_fleet
 *   ./step_fleet crates/prt-capi/examples/step_fleet.json
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "prt_energy.h"

#define CHECK(call)                                                            \
  do {                                                                         \
    prt_status status_ = (call);                                               \
    if (status_ != PRT_STATUS_OK) {                                            \
      fprintf(stderr, "%s: status %d: %s\n", #call, (int)status_,              \
              prt_last_error_message());                                       \
      return 1;                                                                \
    }                                                                          \
  } while (0)

/* The whole file as a NUL-terminated string (the caller frees it), or NULL. */
static char *read_file(const char *path) {
  FILE *f = fopen(path, "rb");
  if (f == NULL) return NULL;
  char *text = NULL;
  size_t len = 0, cap = 0, got;
  char chunk[4096];
  while ((got = fread(chunk, 1, sizeof chunk, f)) > 0) {
    if (len + got + 1 > cap) {
      cap = 2 * (len + got + 1);
      char *grown = realloc(text, cap);
      if (grown == NULL) break;
      text = grown;
    }
    memcpy(text + len, chunk, got);
    len += got;
  }
  fclose(f);
  if (text != NULL) text[len] = '\0';
  return text;
}

static int run(prt_fleet *fleet) {
  size_t pod;
  CHECK(prt_fleet_add(fleet, "loop", &pod));
  CHECK(prt_fleet_add(fleet, "hill", &pod));
  CHECK(prt_fleet_add_at(fleet, "loop", 10.0, 5.0, &pod));
  const size_t n = prt_fleet_len(fleet);
  printf("pods %zu\n", n);

  double *s = calloc(n, sizeof *s), *v = calloc(n, sizeof *v);
  double *ahead = calloc(n, sizeof *ahead), *ref = calloc(n, sizeof *ref);
  double *limit = calloc(n, sizeof *limit), *accel = calloc(n, sizeof *accel);
  double *length = calloc(n, sizeof *length);
  double *before = calloc(n, sizeof *before), *after = calloc(n, sizeof *after);
  int failed = 1;
  const double dt = 0.1;

  /* the library moves the pods: follow the minimum-time speed 2 s and
   * 1 m ahead, under the speed limit here, within -1 and 0.8 m/s² */
  for (int k = 0; k < 150; k++) {
    if (prt_fleet_read(fleet, PRT_COLUMN_S_M, s, n) != PRT_STATUS_OK) goto done;
    if (prt_fleet_read(fleet, PRT_COLUMN_SPEED_MPS, v, n) != PRT_STATUS_OK) goto done;
    for (size_t i = 0; i < n; i++) ahead[i] = s[i] + 2.0 * v[i] + 1.0;
    if (prt_fleet_minimum_time_speeds(fleet, ahead, n, ref, n) != PRT_STATUS_OK) goto done;
    if (prt_fleet_speed_limits(fleet, s, n, limit, n) != PRT_STATUS_OK) goto done;
    for (size_t i = 0; i < n; i++) {
      double target = fmin(ref[i], limit[i]);
      accel[i] = fmax(-1.0, fmin(0.8, (target - v[i]) / 2.0));
    }
    if (prt_fleet_step(fleet, &dt, 1, accel, n) != PRT_STATUS_OK) goto done;
  }

  /* the simulator moves them: on at the speed they have, held at the end */
  if (prt_fleet_route_lengths(fleet, length, n) != PRT_STATUS_OK) goto done;
  for (int k = 0; k < 30; k++) {
    if (prt_fleet_read(fleet, PRT_COLUMN_S_M, s, n) != PRT_STATUS_OK) goto done;
    if (prt_fleet_read(fleet, PRT_COLUMN_SPEED_MPS, v, n) != PRT_STATUS_OK) goto done;
    for (size_t i = 0; i < n; i++) {
      s[i] = s[i] + v[i] * dt;
      if (s[i] >= length[i]) {
        s[i] = length[i];
        v[i] = 0.0;
      }
    }
    if (prt_fleet_advance(fleet, &dt, 1, s, n, v, n) != PRT_STATUS_OK) goto done;
  }

  /* a step that sends pod 1 back is refused, and moves no pod */
  if (prt_fleet_read(fleet, PRT_COLUMN_ENERGY_NET_J, before, n) != PRT_STATUS_OK) goto done;
  if (prt_fleet_read(fleet, PRT_COLUMN_S_M, s, n) != PRT_STATUS_OK) goto done;
  if (prt_fleet_read(fleet, PRT_COLUMN_SPEED_MPS, v, n) != PRT_STATUS_OK) goto done;
  s[1] -= 1.0;
  prt_status status = prt_fleet_advance(fleet, &dt, 1, s, n, v, n);
  size_t bad_pod = 99;
  bool named = prt_last_error_pod(&bad_pod);
  printf("bad step: status %d, pod %zu%s: %s\n", (int)status, bad_pod,
         named ? "" : " (none)", prt_last_error_message());
  if (prt_fleet_read(fleet, PRT_COLUMN_ENERGY_NET_J, after, n) != PRT_STATUS_OK) goto done;
  printf("unchanged: %s\n", memcmp(before, after, n * sizeof *after) == 0 ? "yes" : "no");
  printf("short array: status %d\n", (int)prt_fleet_advance(fleet, &dt, 1, s, n - 1, v, n));
  /* the message belongs to the last call: read it after the call returns */
  status = prt_fleet_add(fleet, "nope", NULL);
  printf("unknown route: status %d: %s\n", (int)status, prt_last_error_message());
  printf("null fleet: status %d\n", (int)prt_fleet_step(NULL, &dt, 1, accel, n));
  printf("steps %llu\n", (unsigned long long)prt_fleet_steps(fleet));

  static const prt_column columns[] = {
      PRT_COLUMN_S_M,          PRT_COLUMN_SPEED_MPS,        PRT_COLUMN_TIME_S,
      PRT_COLUMN_ENERGY_NET_J, PRT_COLUMN_ENERGY_MOTORING_J, PRT_COLUMN_ENERGY_BRAKING_J,
      PRT_COLUMN_ENERGY_KINETIC_J, PRT_COLUMN_ENERGY_AERO_J, PRT_COLUMN_ENERGY_LOSS_J,
      PRT_COLUMN_ENERGY_GRADE_J};
  static const char *names[] = {"s_m", "speed_mps", "time_s", "energy_net_j",
                                "energy_motoring_j", "energy_braking_j", "energy_kinetic_j",
                                "energy_aero_j", "energy_loss_j", "energy_grade_j"};
  double *values[sizeof columns / sizeof columns[0]] = {0};
  for (size_t c = 0; c < sizeof columns / sizeof columns[0]; c++) {
    values[c] = calloc(n, sizeof(double));
    if (values[c] == NULL ||
        prt_fleet_read(fleet, (uint32_t)columns[c], values[c], n) != PRT_STATUS_OK) {
      for (size_t d = 0; d <= c; d++) free(values[d]);
      goto done;
    }
  }
  for (size_t i = 0; i < n; i++) {
    printf("pod %zu:", i);
    for (size_t c = 0; c < sizeof columns / sizeof columns[0]; c++)
      printf(" %s %.17g", names[c], values[c][i]);
    printf("\n");
  }
  for (size_t c = 0; c < sizeof columns / sizeof columns[0]; c++) free(values[c]);
  failed = 0;

done:
  if (failed) fprintf(stderr, "failed: %s\n", prt_last_error_message());
  free(s);
  free(v);
  free(ahead);
  free(ref);
  free(limit);
  free(accel);
  free(length);
  free(before);
  free(after);
  return failed;
}

int main(int argc, char **argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s INPUT.json\n", argv[0]);
    return 2;
  }
  char *json = read_file(argv[1]);
  if (json == NULL) {
    fprintf(stderr, "%s: cannot read\n", argv[1]);
    return 2;
  }
  printf("prt-energy %s\n", prt_version());
  prt_fleet *fleet = NULL;
  prt_status status = prt_fleet_from_json(json, &fleet);
  free(json);
  if (status != PRT_STATUS_OK) {
    fprintf(stderr, "input: status %d: %s\n", (int)status, prt_last_error_message());
    return 1;
  }
  int failed = run(fleet);
  prt_fleet_free(fleet);
  printf("done\n");
  return failed;
}

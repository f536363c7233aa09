/*
 * vbm inside Code_Saturne 6.0: the rotor momentum source of every cell, each iteration.
 *
 * Once (first call): create the vbm model from VBM_CONFIG (environment variable, default
 * "rotor.json" in the run folder), set the MPI sum on Code_Saturne's communicator, register the
 * cells of this rank and its ghost cells as the halo (centres, volumes, and bounding boxes for
 * a floating disk).
 * Then ask vbm once for its disk cells (the sparse path: the cost of a call does not grow with
 * the mesh; ask again if a disk moves). Each call for the velocity: pass the disk cells'
 * velocities and densities, get their source per unit volume S, and add, per disk cell of
 * volume V, st_exp += V S.
 *
 * The recipe for a collocated solver (Rhie-Chow face interpolation), measured in the README:
 * the face interpolation must balance the pressure gradient against the rotor force, or the
 * pressure of the thin loaded layer decouples and the disk cells see far too much inflow. In
 * Code_Saturne that is the hydrostatic-pressure setting (iphydr = 1, make_setup.py), which
 * balances the explicit source terms only; so the rotor force goes in explicitly, whole.
 * VBM_CS_IMPLICIT=1 instead splits it with vbm's implicit coefficient a = d(S.n)/d(u.n) <= 0,
 *     st_exp += V (S - a n (n.u)),   st_imp += V a n n^T
 * (Code_Saturne solves rho V du/dt + ... = st_imp u + st_exp), which damps a stiff rotor (hover)
 * but hides the part a n (n.u) from the balance.
 * Checkpoint and restart: whenever Code_Saturne writes its checkpoint (and at the last
 * iteration), the vbm state (vbm_model_save_state: pitch, trim memory, flapping, inflow, time)
 * goes with it into checkpoint/vbm_state.json, and each rank's relaxed force (this adapter's own
 * state) into checkpoint/vbm_applied_<rank>.bin; a run restarted from that checkpoint reads
 * both from restart/ and goes on as if never stopped (same partition).
 * The MPI sum is the checked kind: a failing MPI_Allreduce stops the call on every rank with
 * nothing changed, and the run with a message.
 * VBM_CS_STEER=1 steers the rotor while the run goes on, as a host's run-time control would:
 * at a third of the iterations the CT target changes (VBM_CS_STEER_CT, default 0.0075), at two
 * thirds the trim switches to the rotor speed, the pitch held, to a thrust (VBM_CS_STEER_THRUST
 * [N], default 560): vbm_model_update_rotor with the run-time keys of the rotor's section.
 * In time (Code_Saturne's constant time step, idtvar = 0; a rotor of actuator lines needs it)
 * vbm advances by the time step before the step's first call (vbm_model_advance), a later call
 * of the same step (sub-iterations) reuses that step's sources, and the force goes in
 * unrelaxed: the lines move with the flow's time.
 * Every call appends the rotor state to rotor.csv (rank 0), one line per iteration. At the
 * last iteration every rank writes the cells next to the rotor axis (centre within 0.75 of
 * its size of the axis) to axis.csv (axis_<rank>.csv on several ranks): the distance s from the
 * hub along n, the inflow -u.n and the pressure.
 */

#include "cs_defs.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#if defined(HAVE_MPI)
#include <mpi.h>
#endif

#include "bft_error.h"
#include "bft_mem.h"
#include "bft_printf.h"
#include "cs_base.h"
#include "cs_field.h"
#include "cs_field_pointer.h"
#include "cs_halo.h"
#include "cs_mesh.h"
#include "cs_mesh_quantities.h"
#include "cs_file.h"
#include "cs_prototypes.h"
#include "cs_restart.h"
#include "cs_time_step.h"
#include "cs_timer.h"

#include "vbm.h"

BEGIN_C_DECLS

static vbm_model *model = NULL;
/* The disk cells (vbm_model_disk_cells) and their velocity, density, source, implicit term. */
static size_t n_disk = 0, *disk_cells = NULL;
static double *velocity = NULL, *density = NULL, *source = NULL, *implicit_coeff = NULL;
/* The relaxed force applied with the explicit recipe (3 per disk cell) [N/m3]. */
static double *applied = NULL;
/* Wall time spent in this function (vbm's share of an iteration) [s]; setup excluded. */
static double vbm_seconds = 0.0;

static void check(int status, const char *call)
{
  if (status != VBM_OK) {
    char message[2048];
    vbm_last_error_message(message, sizeof message);
    bft_error(__FILE__, __LINE__, 0, "vbm: %s failed (status %d): %s\n", call, status, message);
  }
}

#if defined(HAVE_MPI)
/* The sum across ranks; its MPI status goes back to vbm (0: done), which then refuses the call
 * on every rank with nothing changed. Code_Saturne's communicator returns errors rather than
 * aborting only if the host asks (MPI_ERRORS_RETURN); by default MPI aborts first. */
static int mpi_sum(double *buf, size_t n, void *ctx)
{
  (void)ctx;
  if (cs_glob_n_ranks < 2) return 0;
  return MPI_Allreduce(MPI_IN_PLACE, buf, (int)n, MPI_DOUBLE, MPI_SUM, cs_glob_mpi_comm);
}
#endif

/* Bounding boxes of the cells from their faces' vertices (any polyhedral mesh), then copied
 * to the ghost cells from the ranks that own them (a ghost's box must be its owner's: vbm
 * evaluates a ghost the disk cuts as its owner does, to load this rank's share of its force). */
static void cell_boxes(const cs_mesh_t *m, double *lo, double *hi)
{
  const cs_lnum_t n = m->n_cells, n_all = m->n_cells_with_ghosts;
  for (cs_lnum_t c = 0; c < n_all; c++)
    for (int k = 0; k < 3; k++) {
      lo[3 * c + k] = HUGE_VAL;
      hi[3 * c + k] = -HUGE_VAL;
    }
  const cs_real_t *x = m->vtx_coord;
#define GROW(cell, v)                                         \
  do {                                                        \
    for (int k = 0; k < 3; k++) {                             \
      double xv = x[3 * (v) + k];                             \
      if (xv < lo[3 * (cell) + k]) lo[3 * (cell) + k] = xv;   \
      if (xv > hi[3 * (cell) + k]) hi[3 * (cell) + k] = xv;   \
    }                                                         \
  } while (0)
  for (cs_lnum_t f = 0; f < m->n_i_faces; f++)
    for (cs_lnum_t s = 0; s < 2; s++) {
      cs_lnum_t c = m->i_face_cells[f][s];
      if (c >= n) continue; /* a ghost: its box comes from its owner */
      for (cs_lnum_t j = m->i_face_vtx_idx[f]; j < m->i_face_vtx_idx[f + 1]; j++)
        GROW(c, m->i_face_vtx_lst[j]);
    }
  for (cs_lnum_t f = 0; f < m->n_b_faces; f++) {
    cs_lnum_t c = m->b_face_cells[f];
    for (cs_lnum_t j = m->b_face_vtx_idx[f]; j < m->b_face_vtx_idx[f + 1]; j++)
      GROW(c, m->b_face_vtx_lst[j]);
  }
#undef GROW
  if (m->halo != NULL) {
    cs_halo_sync_var_strided(m->halo, CS_HALO_EXTENDED, lo, 3);
    cs_halo_sync_var_strided(m->halo, CS_HALO_EXTENDED, hi, 3);
  }
}

static void setup(void)
{
  const cs_mesh_t *m = cs_glob_mesh;
  const cs_mesh_quantities_t *q = cs_glob_mesh_quantities;
  const cs_lnum_t n = m->n_cells, n_all = m->n_cells_with_ghosts;
  const char *config = getenv("VBM_CONFIG");
  check(vbm_model_create_from_file(config ? config : "rotor.json", &model), "create");
#if defined(HAVE_MPI)
  check(vbm_model_set_allreduce_checked(model, mpi_sum, NULL), "set_allreduce_checked");
#endif
  /* This rank's cells, then its ghost cells (Code_Saturne keeps them last, with their centres,
   * volumes and velocities): vbm reads the ghosts for the velocity around its disk cells and never
   * loads them, so the rotor is the same on any number of ranks. */
  double *lo, *hi;
  BFT_MALLOC(lo, 3 * n_all, double);
  BFT_MALLOC(hi, 3 * n_all, double);
  cell_boxes(m, lo, hi);
  check(vbm_model_set_cells(model, (size_t)n_all, q->cell_cen, q->cell_vol), "set_cells");
  check(vbm_model_set_cell_boxes(model, (size_t)n_all, lo, hi), "set_cell_boxes");
  check(vbm_model_set_halo_cells(model, (size_t)(n_all - n)), "set_halo_cells");
  BFT_FREE(lo);
  BFT_FREE(hi);
  check(vbm_model_disk_cell_count(model, &n_disk), "disk_cell_count");
  BFT_MALLOC(disk_cells, n_disk, size_t);
  check(vbm_model_disk_cells(model, disk_cells, n_disk), "disk_cells");
  BFT_MALLOC(velocity, 3 * n_disk, double);
  BFT_MALLOC(density, n_disk, double);
  BFT_MALLOC(source, 3 * n_disk, double);
  BFT_MALLOC(implicit_coeff, n_disk, double);
  bft_printf("vbm %s: %ld cells registered on this rank (%ld ghosts), %ld read or loaded\n",
             vbm_version(), (long)n_all, (long)(n_all - n), (long)n_disk);
}

/* VBM_CS_STEER=1: the run-time changes of the top of this file, at a third and two thirds of
 * the run. */
static void steer(void)
{
  static int on = -1;
  if (on < 0) on = getenv("VBM_CS_STEER") != NULL;
  if (!on) return;
  const int it = cs_glob_time_step->nt_cur, n = cs_glob_time_step->nt_max;
  char update[160];
  if (it == n / 3) {
    const char *ct = getenv("VBM_CS_STEER_CT");
    snprintf(update, sizeof update, "{\"trim\": {\"target\": {\"ct\": %s}}}", ct ? ct : "0.0075");
  } else if (it == 2 * n / 3) {
    const char *thrust = getenv("VBM_CS_STEER_THRUST");
    snprintf(update, sizeof update,
             "{\"trim\": {\"controls\": [\"rpm\"], \"target\": {\"thrust\": %s}}}",
             thrust ? thrust : "560");
  } else {
    return;
  }
  check(vbm_model_update_rotor(model, 0, update), "update_rotor");
  bft_printf("vbm: iteration %d: update_rotor %s\n", it, update);
}

static void report(void)
{
  vbm_rotor_state s;
  check(vbm_model_rotor_state_sized(model, 0, &s, sizeof s), "rotor_state");
  if (cs_glob_rank_id > 0) return;
  static FILE *out = NULL;
  if (out == NULL) {
    out = fopen("rotor.csv", "w");
    fprintf(out, "iteration,time,thrust,torque,power,ct,cq,collective_deg,trim_residual,"
                 "trim_iterations,disk_cells,disk_area,inflow,vbm_seconds,rpm\n");
  }
  fprintf(out, "%d,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%llu,%llu,%.17g,%.17g,%.6g,%.17g\n",
          cs_glob_time_step->nt_cur, cs_glob_time_step->t_cur, s.thrust, s.torque, s.power, s.ct, s.cq,
          s.collective_deg, s.trim_residual, (unsigned long long)s.trim_iterations,
          (unsigned long long)s.disk_cells_global, s.disk_area, s.inflow, vbm_seconds, s.rpm);
  fflush(out);
}

/* The cells next to the axis of the rotor with hub `centre` and normal `nv`: s, -u.n, p. */
static void write_axis(const double centre[3], const double nv[3])
{
  char name[64];
  if (cs_glob_n_ranks > 1)
    snprintf(name, sizeof name, "axis_%d.csv", cs_glob_rank_id);
  else
    snprintf(name, sizeof name, "axis.csv");
  FILE *out = fopen(name, "w");
  if (out == NULL) return;
  fprintf(out, "s_m,inflow_m_s,pressure_pa\n");
  const cs_real_3_t *x = (const cs_real_3_t *)cs_glob_mesh_quantities->cell_cen;
  const cs_real_t *vol = cs_glob_mesh_quantities->cell_vol;
  const cs_real_3_t *u = (const cs_real_3_t *)CS_F_(vel)->val;
  const cs_real_t *p = CS_F_(p)->val;
  for (cs_lnum_t c = 0; c < cs_glob_mesh->n_cells; c++) {
    double d[3], s = 0.0, off = 0.0, un = 0.0;
    for (int k = 0; k < 3; k++) {
      d[k] = x[c][k] - centre[k];
      s += d[k] * nv[k];
      un += u[c][k] * nv[k];
    }
    for (int k = 0; k < 3; k++) off += (d[k] - s * nv[k]) * (d[k] - s * nv[k]);
    if (sqrt(off) < 0.75 * cbrt(vol[c])) fprintf(out, "%.17g,%.17g,%.17g\n", s, -un, p[c]);
  }
  fclose(out);
}

/* The file `name` of this rank in `folder`, e.g. checkpoint/vbm_applied_0.bin. */
static void applied_file(char *out, size_t cap, const char *folder)
{
  snprintf(out, cap, "%s/vbm_applied_%d.bin", folder, cs_glob_rank_id < 0 ? 0 : cs_glob_rank_id);
}

/* Writes `len` bytes to `path` whole or not at all: into path.tmp, then renamed over it. */
static void write_whole(const char *path, const void *data, size_t len)
{
  char tmp[512];
  snprintf(tmp, sizeof tmp, "%s.tmp", path);
  FILE *f = fopen(tmp, "wb");
  if (f == NULL || fwrite(data, 1, len, f) != len || fclose(f) != 0 || rename(tmp, path) != 0)
    bft_error(__FILE__, __LINE__, 0, "vbm: cannot write %s\n", path);
}

/* The vbm state and this rank's relaxed force into checkpoint/, beside Code_Saturne's own. */
static void save_checkpoint(void)
{
  size_t len = 0;
  check(vbm_model_save_state(model, NULL, 0, &len), "save_state (size)");
  char *state;
  BFT_MALLOC(state, len, char);
  check(vbm_model_save_state(model, state, len, &len), "save_state");
  cs_file_mkdir_default("checkpoint");
  if (cs_glob_rank_id <= 0) write_whole("checkpoint/vbm_state.json", state, len - 1);
  BFT_FREE(state);
  if (applied != NULL) {
    char path[256];
    applied_file(path, sizeof path, "checkpoint");
    write_whole(path, applied, 3 * n_disk * sizeof(double));
  }
}

/* Reads a whole file into a new NUL-terminated buffer (BFT_FREE it); its size in *len. */
static char *read_whole(const char *path, size_t *len)
{
  FILE *f = fopen(path, "rb");
  if (f == NULL) bft_error(__FILE__, __LINE__, 0, "vbm: restart: cannot open %s\n", path);
  fseek(f, 0, SEEK_END);
  *len = (size_t)ftell(f);
  rewind(f);
  char *data;
  BFT_MALLOC(data, *len + 1, char);
  if (fread(data, 1, *len, f) != *len)
    bft_error(__FILE__, __LINE__, 0, "vbm: restart: cannot read %s\n", path);
  fclose(f);
  data[*len] = '\0';
  return data;
}

/* On a restart: the vbm state as the checkpoint left it (1), or nothing to restore (0: a
 * checkpoint of a run without the rotor; the rotor starts from its configuration). */
static int restore_state(void)
{
  FILE *probe = fopen("restart/vbm_state.json", "rb");
  if (probe == NULL) {
    bft_printf("vbm: the restart has no vbm state: the rotor starts from its configuration\n");
    return 0;
  }
  fclose(probe);
  size_t len;
  char *state = read_whole("restart/vbm_state.json", &len);
  check(vbm_model_restore_state(model, state), "restore_state");
  BFT_FREE(state);
  bft_printf("vbm: restarted from restart/vbm_state.json\n");
  return 1;
}

/* On a restart: this rank's relaxed force (n values) as the checkpoint left it. */
static void restore_applied(double *force, size_t n)
{
  char path[256];
  applied_file(path, sizeof path, "restart");
  size_t len;
  char *saved = read_whole(path, &len);
  if (len != n * sizeof(double))
    bft_error(__FILE__, __LINE__, 0,
              "vbm: restart: %s holds %zu values, this rank has %zu: restart on the same "
              "partition (number of ranks)\n", path, len / sizeof(double), n);
  memcpy(force, saved, len);
  BFT_FREE(saved);
}

void
cs_user_source_terms(cs_domain_t  *domain,
                     int           f_id,
                     cs_real_t    *st_exp,
                     cs_real_t    *st_imp)
{
  CS_UNUSED(domain);
  if (f_id != CS_F_(vel)->id) return;
  /* VBM_DISABLE=1: the same case without the rotor, to time what vbm adds. */
  static int disabled = -1;
  if (disabled < 0) disabled = getenv("VBM_DISABLE") != NULL;
  if (disabled) return;
  /* 1 once a restart has put the vbm state back: the relaxed force comes back too. */
  static int restarted = 0;
  if (model == NULL) {
    setup();
    restarted = cs_restart_present() && restore_state();
  }
  steer();
  const double start = cs_timer_wtime();

  const cs_real_t *vol = cs_glob_mesh_quantities->cell_vol;
  const cs_real_3_t *u = (const cs_real_3_t *)CS_F_(vel)->val;
  const cs_real_t *rho = CS_F_(rho)->val;
  for (size_t i = 0; i < n_disk; i++) {
    const size_t c = disk_cells[i];
    for (int k = 0; k < 3; k++) velocity[3 * i + k] = u[c][k];
    density[i] = rho[c];
  }
  /* The whole source explicit, unless VBM_CS_IMPLICIT=1 (see the top of this file). */
  static int explicit_only = -1;
  if (explicit_only < 0) explicit_only = getenv("VBM_CS_IMPLICIT") == NULL;
  /* In time: one advance and one evaluation per time step (see the top of this file). */
  const cs_time_step_t *now = cs_glob_time_step;
  const int in_time = cs_glob_time_step_options->idtvar == 0;
  static int evaluated_at = -1;
  const int fresh = !in_time || now->nt_cur != evaluated_at;
  if (in_time && fresh) check(vbm_model_advance(model, now->dt_ref), "advance");
  if (fresh)
    check(vbm_model_compute_sources_sparse(model, n_disk, disk_cells, velocity, density, source,
                                           explicit_only ? NULL : implicit_coeff),
          "compute_sources_sparse");
  evaluated_at = now->nt_cur;
  if (explicit_only && !in_time) {
    /* Without the implicit part nothing damps the loop from velocity to force to velocity:
     * the force applied is relaxed toward vbm's, S <- S + w (S_vbm - S), w = VBM_CS_RELAXATION
     * (default 0.5); the converged force is vbm's. */
    static double relaxation = -1.0;
    static int first = 1;
    if (relaxation < 0.0) {
      const char *w = getenv("VBM_CS_RELAXATION");
      relaxation = w ? atof(w) : 0.5;
      BFT_MALLOC(applied, 3 * n_disk, double);
      if (restarted) {
        restore_applied(applied, 3 * n_disk);
        first = 0;
      }
    }
    for (size_t k = 0; k < 3 * n_disk; k++)
      applied[k] = first ? source[k] : applied[k] + relaxation * (source[k] - applied[k]);
    first = 0;
    for (size_t k = 0; k < 3 * n_disk; k++) source[k] = applied[k];
  }
  if (explicit_only)
    for (size_t d = 0; d < n_disk; d++) implicit_coeff[d] = 0.0;

  /* The implicit term acts along the disk normal, as the rotor stands now (one rotor). */
  vbm_rotor_state state;
  check(vbm_model_rotor_state_sized(model, 0, &state, sizeof state), "rotor_state");
  const double *nv = state.normal;
  cs_real_3_t *exp3 = (cs_real_3_t *)st_exp;
  cs_real_33_t *imp33 = (cs_real_33_t *)st_imp;
  for (size_t d = 0; d < n_disk; d++) {
    const size_t c = disk_cells[d];
    if (c >= (size_t)cs_glob_mesh->n_cells) continue; /* a ghost: read, never loaded */
    const double a = implicit_coeff[d];
    const double un = nv[0] * u[c][0] + nv[1] * u[c][1] + nv[2] * u[c][2];
    for (int i = 0; i < 3; i++) {
      exp3[c][i] += vol[c] * (source[3 * d + i] - a * nv[i] * un);
      for (int j = 0; j < 3; j++) imp33[c][i][j] += vol[c] * a * nv[i] * nv[j];
    }
  }
  vbm_seconds += cs_timer_wtime() - start;
  const cs_time_step_t *ts = cs_glob_time_step;
  if (cs_restart_checkpoint_required(ts) || ts->nt_cur == ts->nt_max) save_checkpoint();
  report();
  if (cs_glob_time_step->nt_cur == cs_glob_time_step->nt_max) write_axis(state.centre, nv);
}

END_C_DECLS

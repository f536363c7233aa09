/*
 * vbm Code_Saturne case: at the last iteration, the x-momentum balance of the flow over the
 * domain boundary (inlet, outlet and symmetry sides): the rotor thrust it implies,
 *     T = -sum_faces (mdot u_x + p n_x A)
 * (steady flow, no walls; symmetry faces carry no x-force), written to balance.csv on rank 0
 * with the mean wall time per iteration.
 */

#include "cs_defs.h"

#include <stdio.h>

#include "cs_field.h"
#include "cs_field_pointer.h"
#include "cs_mesh.h"
#include "cs_mesh_quantities.h"
#include "cs_parall.h"
#include "cs_prototypes.h"
#include "cs_time_step.h"
#include "cs_timer.h"

BEGIN_C_DECLS

void
cs_user_extra_operations(cs_domain_t *domain)
{
  CS_UNUSED(domain);
  static double start = -1.0;
  static int start_iteration = 0;
  const cs_time_step_t *ts = cs_glob_time_step;
  if (start < 0.0) {
    start = cs_timer_wtime();
    start_iteration = ts->nt_cur;
  }
  if (ts->nt_cur != ts->nt_max) return;

  const cs_mesh_t *m = cs_glob_mesh;
  const cs_real_3_t *normal = (const cs_real_3_t *)cs_glob_mesh_quantities->b_face_normal;
  const cs_field_t *vel = CS_F_(vel), *pr = CS_F_(p);
  const cs_real_3_t *u = (const cs_real_3_t *)vel->val;
  const cs_real_3_t *ua = (const cs_real_3_t *)vel->bc_coeffs->a;
  const cs_real_33_t *ub = (const cs_real_33_t *)vel->bc_coeffs->b;
  const cs_real_t *pa = pr->bc_coeffs->a, *pb = pr->bc_coeffs->b;
  int flux_id = cs_field_get_key_int(vel, cs_field_key_id("boundary_mass_flux_id"));
  const cs_real_t *mdot = cs_field_by_id(flux_id)->val;

  double sums[2] = {0.0, 0.0}; /* momentum flux, pressure force (x) */
  for (cs_lnum_t f = 0; f < m->n_b_faces; f++) {
    cs_lnum_t c = m->b_face_cells[f];
    double uf = ua[f][0];
    for (int j = 0; j < 3; j++) uf += ub[f][0][j] * u[c][j];
    double pf = pa[f] + pb[f] * pr->val[c];
    sums[0] += mdot[f] * uf;
    sums[1] += pf * normal[f][0];
  }
  cs_parall_sum(2, CS_DOUBLE, sums);
  double elapsed = cs_timer_wtime() - start;
  int iterations = ts->nt_cur - start_iteration;
  if (cs_glob_rank_id <= 0) {
    FILE *out = fopen("balance.csv", "w");
    fprintf(out, "momentum_flux,pressure_force,thrust_from_balance,iterations,seconds_per_iteration\n");
    fprintf(out, "%.17g,%.17g,%.17g,%d,%.6g\n", sums[0], sums[1], -(sums[0] + sums[1]),
            iterations, iterations > 0 ? elapsed / iterations : 0.0);
    fclose(out);
  }
}

END_C_DECLS

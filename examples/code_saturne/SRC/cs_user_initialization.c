/*
 * vbm Code_Saturne case: the velocity starts at the free stream (VBM_FREESTREAM_X/Y/Z set by
 * run.sh, default (-20, 0, 0) m/s) instead of at rest.
 */

#include "cs_defs.h"

#include <stdlib.h>

#include "cs_field.h"
#include "cs_field_pointer.h"
#include "cs_mesh.h"
#include "cs_prototypes.h"

BEGIN_C_DECLS

void
cs_user_initialization(cs_domain_t *domain)
{
  CS_UNUSED(domain);
  const char *names[3] = {"VBM_FREESTREAM_X", "VBM_FREESTREAM_Y", "VBM_FREESTREAM_Z"};
  double v[3] = {-20.0, 0.0, 0.0};
  for (int k = 0; k < 3; k++) {
    const char *s = getenv(names[k]);
    if (s != NULL) v[k] = atof(s);
  }
  cs_real_3_t *u = (cs_real_3_t *)CS_F_(vel)->val;
  for (cs_lnum_t c = 0; c < cs_glob_mesh->n_cells_with_ghosts; c++)
    for (int k = 0; k < 3; k++) u[c][k] = v[k];
}

END_C_DECLS

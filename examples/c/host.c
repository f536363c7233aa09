/* A minimal finite-volume "solver dummy" in C: a Cartesian box of cells around a rotor,
 * uniform inflow, ten source evaluations (the rotor trims every second one), then the
 * rotor's thrust, torque, CT and collective to full precision; then 20 time steps, with a
 * checkpoint and a restart half-way (the vbm state written to a file with the host's
 * checkpoint, a new model made and the state read back); then a new run steered at run time
 * (a pitch set, a new CT target, then the rotor speed trimmed to a thrust). It uses the
 * sparse path: vbm
 * names its disk cells once, and each iteration the host gathers their velocity and scatters
 * their sources, so the cost does not grow with the mesh (vbm_model_compute_sources is the
 * dense call over every cell).
 *
 *   gcc -std=c99 -Iinclude examples/c/host.c -Ltarget/release -lvbm -o host
 *   ./host examples/host_rotor.json [CHECKPOINT_FILE [LINE_CONFIG]]
 *
 * Last, an actuator line (examples/host_line.json) steps through 24 time steps.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vbm.h"

enum { NX = 48, NY = 48, NZ = 4 };

static void check(int status, const char *what) {
    if (status != VBM_OK) {
        char message[2048];
        vbm_last_error_message(message, sizeof message);
        fprintf(stderr, "%s failed with status %d: %s\n", what, status, message);
        exit(1);
    }
}

/* The host's checkpoint: the vbm state (versioned JSON) into `path`, beside the host's own
 * fields. A real host writes to a temporary name and renames it into place. */
static void save_checkpoint(const vbm_model *model, const char *path) {
    size_t length = 0;
    check(vbm_model_save_state(model, NULL, 0, &length), "vbm_model_save_state (size)");
    char *state = malloc(length);
    if (!state) exit(1);
    check(vbm_model_save_state(model, state, length, &length), "vbm_model_save_state");
    FILE *file = fopen(path, "w");
    if (!file || fputs(state, file) == EOF || fclose(file) != 0) {
        fprintf(stderr, "cannot write the checkpoint %s\n", path);
        exit(1);
    }
    free(state);
}

/* The restart: a new model from the same configuration, the cells registered again, then the
 * state of the checkpoint `path` put back. */
static vbm_model *restart(const char *config, const char *path, size_t n, const double *centres,
                          const double *volumes) {
    FILE *file = fopen(path, "r");
    if (!file) {
        fprintf(stderr, "cannot read the checkpoint %s\n", path);
        exit(1);
    }
    fseek(file, 0, SEEK_END);
    long length = ftell(file);
    rewind(file);
    char *state = malloc((size_t)length + 1);
    if (!state || fread(state, 1, (size_t)length, file) != (size_t)length) exit(1);
    state[length] = '\0';
    fclose(file);
    vbm_model *model = NULL;
    check(vbm_model_create_from_file(config, &model), "vbm_model_create_from_file");
    check(vbm_model_set_cells(model, n, centres, volumes), "vbm_model_set_cells");
    check(vbm_model_restore_state(model, state), "vbm_model_restore_state");
    free(state);
    return model;
}

/* `count` dense evaluations on the host's velocity. */
static void iterate(vbm_model *model, int count, size_t n, const double *velocity, double *source) {
    for (int i = 0; i < count; ++i)
        check(vbm_model_compute_sources(model, n, velocity, NULL, source, NULL), "vbm_model_compute_sources");
}

/* Since vbm 0.4, run-time control (docs/integration/run-time-control.md): the host steers the
 * rotor between iterations — a pitch, a new trim target, the rotor speed and an rpm trim to a
 * thrust — each change checked and atomic (a refused one changes nothing). */
static void run_time_control(const char *config, size_t n, const double *centres, const double *volumes,
                             const double *velocity, double *source) {
    vbm_model *model = NULL;
    vbm_rotor_state state;
    check(vbm_model_create_from_file(config, &model), "vbm_model_create_from_file");
    check(vbm_model_set_cells(model, n, centres, volumes), "vbm_model_set_cells");
    iterate(model, 10, n, velocity, source);
    /* A pilot's input: 9° collective; the trim (to CT 0.004) goes on from there. */
    const double pitch[3] = {9.0, 0.0, 0.0};
    check(vbm_model_set_rotor_pitch(model, 0, pitch), "vbm_model_set_rotor_pitch");
    /* A new target, updated every call. */
    check(vbm_model_update_rotor(model, 0, "{\"trim\": {\"target\": {\"ct\": 0.005}, \"update_frequency\": 1, \"tolerance\": 1e-9}}"),
          "vbm_model_update_rotor (CT target)");
    iterate(model, 12, n, velocity, source);
    check(vbm_model_rotor_state_sized(model, 0, &state, sizeof state), "vbm_model_rotor_state_sized");
    printf("control_ct %.17g\ncontrol_collective %.17g\n", state.ct, state.collective_deg);
    /* A refused update (a CT target cannot steer the rotor speed) names the key, changes nothing. */
    int status = vbm_model_update_rotor(model, 0, "{\"trim\": {\"controls\": [\"rpm\"]}}");
    char message[1024];
    vbm_last_error_message(message, sizeof message);
    printf("refused_update %d %s\n", status, strstr(message, "trim.target.ct") ? "names trim.target.ct" : message);
    /* The rotor at 1000 rpm with this collective, then its speed trimmed to 250 N. */
    check(vbm_model_set_rotor_speed(model, 0, 1000.0), "vbm_model_set_rotor_speed");
    check(vbm_model_update_rotor(model, 0,
                                 "{\"trim\": {\"mode\": \"thrust\", \"controls\": [\"rpm\"], "
                                 "\"target\": {\"thrust\": 250}}}"),
          "vbm_model_update_rotor (rpm trim)");
    iterate(model, 12, n, velocity, source);
    check(vbm_model_rotor_state_sized(model, 0, &state, sizeof state), "vbm_model_rotor_state_sized");
    printf("control_thrust %.17g\ncontrol_rpm %.17g\n", state.thrust, state.rpm);
    vbm_model_destroy(model);
}

/* Since vbm 0.5, an actuator line (docs/theory/actuator-line.md): the rotor of `config` with
 * each blade at its own azimuth, 24 steps of 1 ms (130° at 900 rpm), each announced with
 * vbm_model_advance before its sources (a line refuses a call without one). Its cells are
 * those within reach of its blades anywhere on the revolution, so the sparse path's cells stay
 * fixed; this host uses the dense call. */
static void line_rotor(const char *config, size_t n, const double *centres, const double *volumes,
                       const double *velocity, double *source) {
    vbm_model *model = NULL;
    check(vbm_model_create_from_file(config, &model), "vbm_model_create_from_file (line)");
    check(vbm_model_set_cells(model, n, centres, volumes), "vbm_model_set_cells (line)");
    vbm_rotor_state state;
    double mean_thrust = 0.0;
    for (int step = 0; step < 24; ++step) {
        check(vbm_model_advance(model, 0.001), "vbm_model_advance (line)");
        check(vbm_model_compute_sources(model, n, velocity, NULL, source, NULL), "vbm_model_compute_sources (line)");
        check(vbm_model_rotor_state_sized(model, 0, &state, sizeof state), "vbm_model_rotor_state_sized (line)");
        mean_thrust += state.thrust / 24.0;
    }
    /* The fluid receives minus the blades' force: the sources add up to -thrust along z. */
    double source_z = 0.0;
    for (size_t c = 0; c < n; ++c) source_z += source[3 * c + 2] * volumes[c];
    printf("line_thrust %.17g\nline_mean_thrust %.17g\nline_source_z %.17g\n", state.thrust, mean_thrust, source_z);
    /* Where its elements act (the rows of its records) and each blade's root loads. */
    size_t elements = 0;
    check(vbm_model_rotor_cell_count(model, 0, &elements), "vbm_model_rotor_cell_count (line)");
    double *positions = malloc(3 * elements * sizeof *positions), blade_loads[3 * 3];
    if (!positions) exit(1);
    check(vbm_model_rotor_line_elements(model, 0, elements, positions, 3, blade_loads),
          "vbm_model_rotor_line_elements");
    printf("line_elements %zu\nline_blade_thrust %.17g\nline_tip_x %.17g\n", elements,
           blade_loads[0] + blade_loads[3] + blade_loads[6], positions[3 * (elements / 3 - 1)]);
    free(positions);
    vbm_model_destroy(model);
}

int main(int argc, char **argv) {
    const char *config = argc > 1 ? argv[1] : "examples/host_rotor.json";
    const char *checkpoint = argc > 2 ? argv[2] : "vbm_checkpoint.json";
    const char *line_config = argc > 3 ? argv[3] : "examples/host_line.json";
    const size_t n = (size_t)NX * NY * NZ;
    const double h = 0.05, lo[3] = {-1.2, -1.2, -0.1};
    double *centres = malloc(3 * n * sizeof *centres);
    double *volumes = malloc(n * sizeof *volumes);
    double *velocity = malloc(3 * n * sizeof *velocity);
    double *source = malloc(3 * n * sizeof *source);
    double *implicit = malloc(n * sizeof *implicit);
    if (!centres || !volumes || !velocity || !source || !implicit) return 1;
    size_t c = 0;
    for (int k = 0; k < NZ; ++k)
        for (int j = 0; j < NY; ++j)
            for (int i = 0; i < NX; ++i, ++c) {
                centres[3 * c + 0] = lo[0] + (i + 0.5) * h;
                centres[3 * c + 1] = lo[1] + (j + 0.5) * h;
                centres[3 * c + 2] = lo[2] + (k + 0.5) * h;
                volumes[c] = h * h * h;
                velocity[3 * c + 0] = 0.0;
                velocity[3 * c + 1] = 0.0;
                velocity[3 * c + 2] = -2.0;
            }

    vbm_model *model = NULL;
    check(vbm_model_create_from_file(config, &model), "vbm_model_create_from_file");
    check(vbm_model_set_cells(model, n, centres, volumes), "vbm_model_set_cells");
    /* The disk cells: ask again after vbm_model_set_cells, a cell geometry or a pose change. */
    size_t m = 0;
    check(vbm_model_disk_cell_count(model, &m), "vbm_model_disk_cell_count");
    size_t *cells = malloc(m * sizeof *cells);
    double *disk_velocity = malloc(3 * m * sizeof *disk_velocity);
    double *disk_source = malloc(3 * m * sizeof *disk_source);
    double *disk_implicit = malloc(m * sizeof *disk_implicit);
    if (!cells || !disk_velocity || !disk_source || !disk_implicit) return 1;
    check(vbm_model_disk_cells(model, cells, m), "vbm_model_disk_cells");
    for (size_t i = 0; i < 3 * n; ++i) source[i] = 0.0;
    for (size_t i = 0; i < n; ++i) implicit[i] = 0.0;
    for (int iteration = 0; iteration < 10; ++iteration) {
        for (size_t i = 0; i < m; ++i)
            for (int k = 0; k < 3; ++k) disk_velocity[3 * i + k] = velocity[3 * cells[i] + k];
        check(vbm_model_compute_sources_sparse(model, m, cells, disk_velocity, NULL, disk_source, disk_implicit),
              "vbm_model_compute_sources_sparse");
        for (size_t i = 0; i < m; ++i) {
            for (int k = 0; k < 3; ++k) source[3 * cells[i] + k] = disk_source[3 * i + k];
            implicit[cells[i]] = disk_implicit[i];
        }
    }
    printf("disk_cells %zu of %zu\n", m, n);
    vbm_rotor_state state;
    check(vbm_model_rotor_state_sized(model, 0, &state, sizeof state), "vbm_model_rotor_state_sized");
    printf("vbm %s\n", vbm_version());
    printf("thrust %.17g\ntorque %.17g\nct %.17g\ncollective %.17g\n", state.thrust, state.torque, state.ct,
           state.collective_deg);
    /* The implicit coefficient acts on the velocity along the disk normal. */
    printf("disk_area %.17g\nnormal_z %.17g\n", state.disk_area, state.normal[2]);
    /* Blade motion (since vbm 0.2): the hinged blades' coning and the in-plane hub force. */
    printf("beta0 %.17g\nbeta1c %.17g\nbeta1s %.17g\nh_force %.17g\ny_force %.17g\n", state.beta0_deg,
           state.beta1c_deg, state.beta1s_deg, state.h_force, state.y_force);
    /* Since vbm 0.3: the mean speed of the air through the disk against the normal. */
    printf("inflow %.17g\n", state.inflow);
    /* Since vbm 0.4: the rotor's per-cell records (the columns of disk_loading.csv, found by
     * name) and the force on the blades of each of its disk cells. */
    size_t rows = 0, dt_column = VBM_RECORD_COLUMNS;
    check(vbm_model_rotor_cell_count(model, 0, &rows), "vbm_model_rotor_cell_count");
    for (size_t c = 0; vbm_record_column_name(c); ++c)
        if (strcmp(vbm_record_column_name(c), "dt") == 0) dt_column = c;
    double *records = malloc(rows * VBM_RECORD_COLUMNS * sizeof *records);
    double *forces = malloc(3 * rows * sizeof *forces);
    if (!records || !forces || dt_column == VBM_RECORD_COLUMNS) return 1;
    check(vbm_model_rotor_records(model, 0, rows, records), "vbm_model_rotor_records");
    check(vbm_model_rotor_cell_forces(model, 0, rows, forces), "vbm_model_rotor_cell_forces");
    double records_thrust = 0.0, positive_dt = 0.0;
    for (size_t k = 0; k < rows; ++k) {
        records_thrust += forces[3 * k + 2]; /* the disk normal is +z */
        positive_dt += records[k * VBM_RECORD_COLUMNS + dt_column] > 0.0;
    }
    printf("records_rows %zu\nrecords_thrust %.17g\nrecords_positive_dt %.17g\n", rows, records_thrust,
           positive_dt);
    free(records);
    free(forces);
    /* Since vbm 0.4, time (docs/theory/time.md): the hub starts to pitch at 0.5 rad/s; 20 steps of 2 ms,
     * each announced with vbm_model_advance before the step's sources. After step 10 the host
     * checkpoints and restarts (docs/integration/restart.md): the run goes on bit for bit. */
    const double pitch_rate[3] = {0.0, 0.5, 0.0};
    check(vbm_model_set_rotor_rates(model, 0, pitch_rate), "vbm_model_set_rotor_rates");
    for (int step = 0; step < 20; ++step) {
        if (step == 10) {
            save_checkpoint(model, checkpoint);
            vbm_model_destroy(model);
            model = restart(config, checkpoint, n, centres, volumes);
            printf("restarted_at_step %d\n", step);
        }
        check(vbm_model_advance(model, 0.002), "vbm_model_advance");
        for (size_t i = 0; i < m; ++i)
            for (int k = 0; k < 3; ++k) disk_velocity[3 * i + k] = velocity[3 * cells[i] + k];
        check(vbm_model_compute_sources_sparse(model, m, cells, disk_velocity, NULL, disk_source, disk_implicit),
              "vbm_model_compute_sources_sparse");
    }
    check(vbm_model_rotor_state_sized(model, 0, &state, sizeof state), "vbm_model_rotor_state_sized");
    printf("time_beta0 %.17g\ntime_beta1c %.17g\ntime_beta1s %.17g\ntime_ct %.17g\n", state.beta0_deg,
           state.beta1c_deg, state.beta1s_deg, state.ct);
    vbm_model_destroy(model);
    run_time_control(config, n, centres, volumes, velocity, source);
    line_rotor(line_config, n, centres, volumes, velocity, source);
    free(centres);
    free(volumes);
    free(velocity);
    free(source);
    free(implicit);
    free(cells);
    free(disk_velocity);
    free(disk_source);
    free(disk_implicit);
    return 0;
}

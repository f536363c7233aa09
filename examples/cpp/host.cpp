// The C host of examples/c in C++17: RAII for the handle, std::vector for the arrays.
//
//   g++ -std=c++17 -Iinclude examples/cpp/host.cpp -Ltarget/release -lvbm -o host_cpp
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "vbm.h"

namespace {

void check(int status, const char *what) {
    if (status != VBM_OK) {
        std::string message(vbm_last_error_message(nullptr, 0) + 1, '\0');
        vbm_last_error_message(message.data(), message.size());
        throw std::runtime_error(std::string(what) + " failed: " + message.c_str());
    }
}

struct Destroy {
    void operator()(vbm_model *m) const { vbm_model_destroy(m); }
};

}  // namespace

int main(int argc, char **argv) {
    const char *config = argc > 1 ? argv[1] : "examples/host_rotor.json";
    constexpr int nx = 48, ny = 48, nz = 4;
    const std::size_t n = std::size_t(nx) * ny * nz;
    const double h = 0.05, lo[3] = {-1.2, -1.2, -0.1};
    std::vector<double> centres(3 * n), volumes(n), velocity(3 * n), source(3 * n), implicit(n);
    std::size_t c = 0;
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i, ++c) {
                centres[3 * c + 0] = lo[0] + (i + 0.5) * h;
                centres[3 * c + 1] = lo[1] + (j + 0.5) * h;
                centres[3 * c + 2] = lo[2] + (k + 0.5) * h;
                volumes[c] = h * h * h;
                velocity[3 * c + 2] = -2.0;
            }
    try {
        vbm_model *raw = nullptr;
        check(vbm_model_create_from_file(config, &raw), "vbm_model_create_from_file");
        std::unique_ptr<vbm_model, Destroy> model(raw);
        check(vbm_model_set_cells(model.get(), n, centres.data(), volumes.data()), "vbm_model_set_cells");
        for (int iteration = 0; iteration < 10; ++iteration)
            check(vbm_model_compute_sources(model.get(), n, velocity.data(), nullptr, source.data(), implicit.data()),
                  "vbm_model_compute_sources");
        vbm_rotor_state state{};
        check(vbm_model_rotor_state_sized(model.get(), 0, &state, sizeof state), "vbm_model_rotor_state_sized");
        std::printf("thrust %.17g\ntorque %.17g\nct %.17g\ncollective %.17g\n", state.thrust, state.torque, state.ct,
                    state.collective_deg);
        std::printf("disk_area %.17g\nnormal_z %.17g\n", state.disk_area, state.normal[2]);
        std::printf("beta0 %.17g\nh_force %.17g\n", state.beta0_deg, state.h_force);
        /* Since vbm 0.3: the mean speed of the air through the disk. */
        std::printf("inflow %.17g\n", state.inflow);
        // Since vbm 0.4: the rotor's per-cell records and the force on the blades of each cell.
        size_t rows = 0;
        check(vbm_model_rotor_cell_count(model.get(), 0, &rows), "vbm_model_rotor_cell_count");
        std::vector<double> records(rows * VBM_RECORD_COLUMNS), forces(3 * rows);
        check(vbm_model_rotor_records(model.get(), 0, rows, records.data()), "vbm_model_rotor_records");
        check(vbm_model_rotor_cell_forces(model.get(), 0, rows, forces.data()), "vbm_model_rotor_cell_forces");
        double records_thrust = 0.0, positive_dt = 0.0;
        const std::string dt = "dt";
        size_t dt_column = 0;
        while (vbm_record_column_name(dt_column) && dt != vbm_record_column_name(dt_column)) ++dt_column;
        for (size_t k = 0; k < rows; ++k) {
            records_thrust += forces[3 * k + 2];
            positive_dt += records[k * VBM_RECORD_COLUMNS + dt_column] > 0.0;
        }
        std::printf("records_rows %zu\nrecords_thrust %.17g\nrecords_positive_dt %.17g\n", rows, records_thrust,
                    positive_dt);
        // Since vbm 0.4, time (docs/theory/time.md): a pitch rate of 0.5 rad/s, 20 steps of 2 ms.
        const double pitch_rate[3] = {0.0, 0.5, 0.0};
        check(vbm_model_set_rotor_rates(model.get(), 0, pitch_rate), "vbm_model_set_rotor_rates");
        for (int step = 0; step < 20; ++step) {
            check(vbm_model_advance(model.get(), 0.002), "vbm_model_advance");
            check(vbm_model_compute_sources(model.get(), n, velocity.data(), nullptr, source.data(), implicit.data()),
                  "vbm_model_compute_sources");
        }
        check(vbm_model_rotor_state_sized(model.get(), 0, &state, sizeof state), "vbm_model_rotor_state_sized");
        std::printf("time_beta0 %.17g\ntime_beta1c %.17g\ntime_beta1s %.17g\ntime_ct %.17g\n", state.beta0_deg,
                    state.beta1c_deg, state.beta1s_deg, state.ct);
        // Since vbm 0.4, run-time control (docs/integration/run-time-control.md): a new run
        // steered by the host — a pitch, a new CT target, then the rotor speed trimmed to 250 N.
        check(vbm_model_create_from_file(config, &raw), "vbm_model_create_from_file");
        std::unique_ptr<vbm_model, Destroy> steered(raw);
        check(vbm_model_set_cells(steered.get(), n, centres.data(), volumes.data()), "vbm_model_set_cells");
        auto iterate = [&](int count) {
            for (int i = 0; i < count; ++i)
                check(vbm_model_compute_sources(steered.get(), n, velocity.data(), nullptr, source.data(), nullptr),
                      "vbm_model_compute_sources");
        };
        iterate(10);
        const double pitch[3] = {9.0, 0.0, 0.0};
        check(vbm_model_set_rotor_pitch(steered.get(), 0, pitch), "vbm_model_set_rotor_pitch");
        check(vbm_model_update_rotor(steered.get(), 0,
                                     R"({"trim": {"target": {"ct": 0.005}, "update_frequency": 1, "tolerance": 1e-9}})"),
              "vbm_model_update_rotor");
        iterate(12);
        check(vbm_model_rotor_state_sized(steered.get(), 0, &state, sizeof state), "vbm_model_rotor_state_sized");
        std::printf("control_ct %.17g\ncontrol_collective %.17g\n", state.ct, state.collective_deg);
        const int refused = vbm_model_update_rotor(steered.get(), 0, R"({"trim": {"controls": ["rpm"]}})");
        std::string message(vbm_last_error_message(nullptr, 0) + 1, '\0');
        vbm_last_error_message(message.data(), message.size());
        const bool named = message.find("trim.target.ct") != std::string::npos;
        std::printf("refused_update %d %s\n", refused, named ? "names trim.target.ct" : message.c_str());
        check(vbm_model_set_rotor_speed(steered.get(), 0, 1000.0), "vbm_model_set_rotor_speed");
        check(vbm_model_update_rotor(steered.get(), 0,
                                     R"({"trim": {"mode": "thrust", "controls": ["rpm"], "target": {"thrust": 250}}})"),
              "vbm_model_update_rotor");
        iterate(12);
        check(vbm_model_rotor_state_sized(steered.get(), 0, &state, sizeof state), "vbm_model_rotor_state_sized");
        std::printf("control_thrust %.17g\ncontrol_rpm %.17g\n", state.thrust, state.rpm);
        // Since vbm 0.5, an actuator line (docs/theory/actuator-line.md): each blade at its own
        // azimuth, 24 steps of 1 ms, each advanced before its sources.
        check(vbm_model_create_from_file("examples/host_line.json", &raw), "vbm_model_create_from_file (line)");
        std::unique_ptr<vbm_model, Destroy> line(raw);
        check(vbm_model_set_cells(line.get(), n, centres.data(), volumes.data()), "vbm_model_set_cells (line)");
        double mean_thrust = 0.0;
        for (int step = 0; step < 24; ++step) {
            check(vbm_model_advance(line.get(), 0.001), "vbm_model_advance (line)");
            check(vbm_model_compute_sources(line.get(), n, velocity.data(), nullptr, source.data(), nullptr),
                  "vbm_model_compute_sources (line)");
            check(vbm_model_rotor_state_sized(line.get(), 0, &state, sizeof state), "vbm_model_rotor_state_sized");
            mean_thrust += state.thrust / 24.0;
        }
        double source_z = 0.0;
        for (std::size_t k = 0; k < n; ++k) source_z += source[3 * k + 2] * volumes[k];
        std::printf("line_thrust %.17g\nline_mean_thrust %.17g\nline_source_z %.17g\n", state.thrust, mean_thrust,
                    source_z);
    } catch (const std::exception &e) {
        std::fprintf(stderr, "%s\n", e.what());
        return 1;
    }
    return 0;
}

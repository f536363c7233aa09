!> vbm — open virtual blade model for CFD: Fortran 2003 bindings of the C API (include/vbm.h).
!>
!> Every function has the exact C name and returns the C status (VBM_OK = 0). Strings passed to
!> vbm must be NUL-terminated: use vbm_c_string(). vbm_error_message() returns the message of
!> the last failure. Arrays are passed as contiguous real(c_double) arrays, interleaved x, y, z.
module vbm
  use, intrinsic :: iso_c_binding
  implicit none
  private

  integer(c_int), parameter, public :: VBM_OK = 0, VBM_ERR_NULL = 1, VBM_ERR_SIZE = 2, &
       VBM_ERR_INPUT = 3, VBM_ERR_CONFIG = 4, VBM_ERR_IO = 5, VBM_ERR_PARSE = 6, &
       VBM_ERR_ORDER = 7, VBM_ERR_RANGE = 8, VBM_ERR_UTF8 = 9, VBM_ERR_PANIC = 10, &
       VBM_ERR_DIVERGED = 11, VBM_ERR_SYSTEM = 12
  !> vbm_rotor_state%trim_status.
  integer(c_int64_t), parameter, public :: VBM_TRIM_IDLE = 0, VBM_TRIM_CONVERGING = 1, &
       VBM_TRIM_CONVERGED = 2, VBM_TRIM_DAMPED = 3, VBM_TRIM_LIMITED = 4, VBM_TRIM_FAILED = 5
  !> Values per disk cell of vbm_model_rotor_records (names: vbm_record_column_name).
  integer(c_size_t), parameter, public :: VBM_RECORD_COLUMNS = 15

  !> The state of one rotor (vbm_rotor_state in vbm.h).
  type, bind(c), public :: vbm_rotor_state
     real(c_double) :: thrust, torque, power, mx, my, ct, cq, cp, cmx, cmy
     real(c_double) :: collective_deg, cyclic_cos_deg, cyclic_sin_deg, trim_residual
     integer(c_int64_t) :: trim_iterations, disk_cells_local, disk_cells_global
     real(c_double) :: disk_area
     real(c_double) :: centre(3), normal(3)
     ! Since vbm 0.2: flapping and in-plane hub forces.
     real(c_double) :: beta0_deg, beta1c_deg, beta1s_deg, h_force, y_force
     ! Since vbm 0.3: mean speed of the air through the disk against the normal [m/s].
     real(c_double) :: inflow
     ! Since vbm 0.4: flap rates [deg/s], trim status (VBM_TRIM_*), flap residual, the
     ! aerodynamic hub moment beside the transmitted mx, my, and the hub's thrust [N].
     real(c_double) :: beta0_rate_deg_s, beta1c_rate_deg_s, beta1s_rate_deg_s
     integer(c_int64_t) :: trim_status
     real(c_double) :: flap_residual, aero_mx, aero_my, hub_thrust
     ! Since 0.4 (run-time control, turbines):
     real(c_double) :: rpm, tip_speed_ratio, cp_wind, ct_wind
     real(c_double) :: shaft_torque
  end type vbm_rotor_state

  public :: vbm_model_create_from_file, vbm_model_create_from_string, vbm_model_destroy, &
       vbm_model_set_cells, vbm_model_set_cell_boxes, vbm_model_set_cell_polyhedra, &
       vbm_model_set_rotor_pose, vbm_model_set_rotor_rates, vbm_model_advance, &
       vbm_model_set_halo_cells, &
       vbm_model_set_allreduce, vbm_model_compute_sources, vbm_model_disk_cell_count, &
       vbm_model_disk_cells, vbm_model_compute_sources_sparse, vbm_model_rotor_count, &
       vbm_model_rotor_state, vbm_model_rotor_state_sized, vbm_model_write_disk_loading_csv, &
       vbm_model_write_trim_history_csv, vbm_last_error_message, vbm_version, &
       vbm_model_set_rotor_cells, vbm_model_rotor_cell_count, vbm_model_rotor_records, &
       vbm_model_rotor_cell_forces, vbm_record_column_name, vbm_record_column_unit, &
       vbm_model_set_rotor_acceleration, vbm_model_set_allreduce_checked, &
       vbm_model_save_state, vbm_model_restore_state, &
       vbm_model_set_rotor_pitch, vbm_model_set_rotor_speed, vbm_model_update_rotor, &
       vbm_model_set_rotor_drive_torque, vbm_model_rotor_line_elements, &
       vbm_update_rotor, vbm_c_string, vbm_error_message, vbm_record_column, vbm_save_state, vbm_restore_state

  interface
     function vbm_model_create_from_file(json_path, out) bind(c, name="vbm_model_create_from_file") result(status)
       import :: c_char, c_ptr, c_int
       character(kind=c_char), dimension(*), intent(in) :: json_path
       type(c_ptr), intent(out) :: out
       integer(c_int) :: status
     end function vbm_model_create_from_file

     function vbm_model_create_from_string(json, base_dir, out) &
          bind(c, name="vbm_model_create_from_string") result(status)
       import :: c_char, c_ptr, c_int
       character(kind=c_char), dimension(*), intent(in) :: json, base_dir
       type(c_ptr), intent(out) :: out
       integer(c_int) :: status
     end function vbm_model_create_from_string

     subroutine vbm_model_destroy(m) bind(c, name="vbm_model_destroy")
       import :: c_ptr
       type(c_ptr), value :: m
     end subroutine vbm_model_destroy

     function vbm_model_set_cells(m, n, centres, volumes) bind(c, name="vbm_model_set_cells") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: n
       real(c_double), dimension(*), intent(in) :: centres, volumes
       integer(c_int) :: status
     end function vbm_model_set_cells

     function vbm_model_set_cell_boxes(m, n, box_min, box_max) bind(c, name="vbm_model_set_cell_boxes") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: n
       real(c_double), dimension(*), intent(in) :: box_min, box_max
       integer(c_int) :: status
     end function vbm_model_set_cell_boxes

     ! Offsets and indices are 0-based, as in C: cell i has the faces cell_faces(i+1) ..
     ! cell_faces(i+2)-1, face f the vertices nodes(face_nodes(f+1)+1 .. face_nodes(f+2)).
     function vbm_model_set_cell_polyhedra(m, n, cell_faces, n_faces, face_nodes, n_nodes, nodes, &
          n_vertices, vertices) bind(c, name="vbm_model_set_cell_polyhedra") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: n, n_faces, n_nodes, n_vertices
       integer(c_size_t), dimension(*), intent(in) :: cell_faces, face_nodes, nodes
       real(c_double), dimension(*), intent(in) :: vertices
       integer(c_int) :: status
     end function vbm_model_set_cell_polyhedra

     function vbm_model_set_rotor_pose(m, rotor, centre, pitch_deg, bank_deg) &
          bind(c, name="vbm_model_set_rotor_pose") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor
       real(c_double), dimension(3), intent(in) :: centre
       real(c_double), value :: pitch_deg, bank_deg
       integer(c_int) :: status
     end function vbm_model_set_rotor_pose

     ! Hub angular velocity (body rates) omega(3) [rad/s], global frame (docs/theory/time.md).
     function vbm_model_set_rotor_rates(m, rotor, omega) &
          bind(c, name="vbm_model_set_rotor_rates") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor
       real(c_double), dimension(3), intent(in) :: omega
       integer(c_int) :: status
     end function vbm_model_set_rotor_rates

     ! Blade pitch: collective, cosine and sine cyclic [deg]; a trim goes on from it.
     function vbm_model_set_rotor_pitch(m, rotor, deg) &
          bind(c, name="vbm_model_set_rotor_pitch") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor
       real(c_double), dimension(3), intent(in) :: deg
       integer(c_int) :: status
     end function vbm_model_set_rotor_pitch

     ! Rotor speed [rev/min] (> 0); an rpm trim goes on from it.
     function vbm_model_set_rotor_speed(m, rotor, rpm) &
          bind(c, name="vbm_model_set_rotor_speed") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor
       real(c_double), value :: rpm
       integer(c_int) :: status
     end function vbm_model_set_rotor_speed

     ! Shaft torque [N·m] (positive: taken from the rotor) of a drive whose torque the host
     ! sets ("drive": {"torque": "host"}), from the next time step on.
     function vbm_model_set_rotor_drive_torque(m, rotor, torque) &
          bind(c, name="vbm_model_set_rotor_drive_torque") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor
       real(c_double), value :: torque
       integer(c_int) :: status
     end function vbm_model_set_rotor_drive_torque

     ! Run-time keys of a rotor (rpm, pitch, flapping, advance_speed, trim) as NUL-terminated
     ! JSON; checked and atomic. vbm_update_rotor takes a Fortran string.
     function vbm_model_update_rotor(m, rotor, json) &
          bind(c, name="vbm_model_update_rotor") result(status)
       import :: c_ptr, c_size_t, c_char, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor
       character(kind=c_char), dimension(*), intent(in) :: json
       integer(c_int) :: status
     end function vbm_model_update_rotor

     ! Time moves on by dt [s] before the next compute_sources (flap equations in time).
     function vbm_model_advance(m, dt) bind(c, name="vbm_model_advance") result(status)
       import :: c_ptr, c_double, c_int
       type(c_ptr), value :: m
       real(c_double), value :: dt
       integer(c_int) :: status
     end function vbm_model_advance

     ! The last count registered cells are this rank's halo (read by the coupling, never loaded).
     function vbm_model_set_halo_cells(m, count) bind(c, name="vbm_model_set_halo_cells") result(status)
       import :: c_ptr, c_size_t, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: count
       integer(c_int) :: status
     end function vbm_model_set_halo_cells

     function vbm_model_set_allreduce(m, sum, ctx) bind(c, name="vbm_model_set_allreduce") result(status)
       import :: c_ptr, c_funptr, c_int
       type(c_ptr), value :: m
       type(c_funptr), value :: sum
       type(c_ptr), value :: ctx
       integer(c_int) :: status
     end function vbm_model_set_allreduce

     !> As vbm_model_set_allreduce, with a callback that returns integer(c_int) 0 on success or
     !> an error code (e.g. the MPI error), which fails the vbm call with VBM_ERR_SYSTEM.
     function vbm_model_set_allreduce_checked(m, sum, ctx) &
          bind(c, name="vbm_model_set_allreduce_checked") result(status)
       import :: c_ptr, c_funptr, c_int
       type(c_ptr), value :: m
       type(c_funptr), value :: sum
       type(c_ptr), value :: ctx
       integer(c_int) :: status
     end function vbm_model_set_allreduce_checked

     function vbm_model_save_state(m, buf, cap, len) bind(c, name="vbm_model_save_state") result(status)
       import :: c_ptr, c_size_t, c_int
       type(c_ptr), value :: m
       type(c_ptr), value :: buf
       integer(c_size_t), value :: cap
       integer(c_size_t), intent(out) :: len
       integer(c_int) :: status
     end function vbm_model_save_state

     function vbm_model_restore_state(m, json) bind(c, name="vbm_model_restore_state") result(status)
       import :: c_ptr, c_char, c_int
       type(c_ptr), value :: m
       character(kind=c_char), dimension(*), intent(in) :: json
       integer(c_int) :: status
     end function vbm_model_restore_state

     function vbm_model_compute_sources(m, n, velocity, density, source, implicit_coeff) &
          bind(c, name="vbm_model_compute_sources") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: n
       real(c_double), dimension(*), intent(in) :: velocity
       type(c_ptr), value :: density          ! c_null_ptr, or c_loc of n densities
       real(c_double), dimension(*), intent(out) :: source
       type(c_ptr), value :: implicit_coeff   ! c_null_ptr, or c_loc of n doubles
       integer(c_int) :: status
     end function vbm_model_compute_sources

     ! The sparse path: the host cells in any disk (0-based, ascending), then sources for
     ! those cells only. Ask for the cells again after set_cells, a geometry or a pose change.
     function vbm_model_disk_cell_count(m, out) bind(c, name="vbm_model_disk_cell_count") result(status)
       import :: c_ptr, c_size_t, c_int
       type(c_ptr), value :: m
       integer(c_size_t), intent(out) :: out
       integer(c_int) :: status
     end function vbm_model_disk_cell_count

     function vbm_model_disk_cells(m, cells, n) bind(c, name="vbm_model_disk_cells") result(status)
       import :: c_ptr, c_size_t, c_int
       type(c_ptr), value :: m
       integer(c_size_t), dimension(*), intent(out) :: cells
       integer(c_size_t), value :: n
       integer(c_int) :: status
     end function vbm_model_disk_cells

     function vbm_model_compute_sources_sparse(m, n, cells, velocity, density, source, implicit_coeff) &
          bind(c, name="vbm_model_compute_sources_sparse") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: n
       integer(c_size_t), dimension(*), intent(in) :: cells
       real(c_double), dimension(*), intent(in) :: velocity
       type(c_ptr), value :: density          ! c_null_ptr, or c_loc of n densities
       real(c_double), dimension(*), intent(out) :: source
       type(c_ptr), value :: implicit_coeff   ! c_null_ptr, or c_loc of n doubles
       integer(c_int) :: status
     end function vbm_model_compute_sources_sparse

     function vbm_model_rotor_count(m, out) bind(c, name="vbm_model_rotor_count") result(status)
       import :: c_ptr, c_size_t, c_int
       type(c_ptr), value :: m
       integer(c_size_t), intent(out) :: out
       integer(c_int) :: status
     end function vbm_model_rotor_count

     function vbm_model_rotor_state(m, rotor, out) bind(c, name="vbm_model_rotor_state") result(status)
       import :: c_ptr, c_size_t, c_int, vbm_rotor_state
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor
       type(vbm_rotor_state), intent(out) :: out
       integer(c_int) :: status
     end function vbm_model_rotor_state

     ! Writes at most size bytes: pass c_sizeof(state) of this module's vbm_rotor_state.
     function vbm_model_rotor_state_sized(m, rotor, out, size) &
          bind(c, name="vbm_model_rotor_state_sized") result(status)
       import :: c_ptr, c_size_t, c_int, vbm_rotor_state
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor
       type(vbm_rotor_state), intent(inout) :: out
       integer(c_size_t), value :: size
       integer(c_int) :: status
     end function vbm_model_rotor_state_sized

     function vbm_model_write_disk_loading_csv(m, rotor, path) &
          bind(c, name="vbm_model_write_disk_loading_csv") result(status)
       import :: c_ptr, c_size_t, c_char, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor
       character(kind=c_char), dimension(*), intent(in) :: path
       integer(c_int) :: status
     end function vbm_model_write_disk_loading_csv

     function vbm_model_write_trim_history_csv(m, rotor, path) &
          bind(c, name="vbm_model_write_trim_history_csv") result(status)
       import :: c_ptr, c_size_t, c_char, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor
       character(kind=c_char), dimension(*), intent(in) :: path
       integer(c_int) :: status
     end function vbm_model_write_trim_history_csv

     function vbm_last_error_message(buf, len) bind(c, name="vbm_last_error_message") result(length)
       import :: c_char, c_size_t
       character(kind=c_char), dimension(*), intent(out) :: buf
       integer(c_size_t), value :: len
       integer(c_size_t) :: length
     end function vbm_last_error_message

     function vbm_version() bind(c, name="vbm_version") result(version)
       import :: c_ptr
       type(c_ptr) :: version
     end function vbm_version

     ! Since vbm 0.4: the hub's linear acceleration [m/s²], global frame.
     function vbm_model_set_rotor_acceleration(m, rotor, acceleration) &
          bind(c, name="vbm_model_set_rotor_acceleration") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor
       real(c_double), dimension(3), intent(in) :: acceleration
       integer(c_int) :: status
     end function vbm_model_set_rotor_acceleration

     ! Since vbm 0.4: a rotor's own cells, and its per-cell records and forces.
     function vbm_model_set_rotor_cells(m, rotor, n, cells, areas) &
          bind(c, name="vbm_model_set_rotor_cells") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor, n
       integer(c_size_t), dimension(*), intent(in) :: cells
       real(c_double), dimension(*), intent(in) :: areas
       integer(c_int) :: status
     end function vbm_model_set_rotor_cells

     function vbm_model_rotor_cell_count(m, rotor, out) &
          bind(c, name="vbm_model_rotor_cell_count") result(status)
       import :: c_ptr, c_size_t, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor
       integer(c_size_t), intent(out) :: out
       integer(c_int) :: status
     end function vbm_model_rotor_cell_count

     function vbm_model_rotor_records(m, rotor, n, records) &
          bind(c, name="vbm_model_rotor_records") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor, n
       real(c_double), dimension(*), intent(out) :: records
       integer(c_int) :: status
     end function vbm_model_rotor_records

     function vbm_model_rotor_cell_forces(m, rotor, n, forces) &
          bind(c, name="vbm_model_rotor_cell_forces") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor, n
       real(c_double), dimension(*), intent(out) :: forces
       integer(c_int) :: status
     end function vbm_model_rotor_cell_forces

     function vbm_model_rotor_line_elements(m, rotor, n, positions, blades, blade_loads) &
          bind(c, name="vbm_model_rotor_line_elements") result(status)
       import :: c_ptr, c_size_t, c_double, c_int
       type(c_ptr), value :: m
       integer(c_size_t), value :: rotor, n
       real(c_double), dimension(*), intent(out) :: positions
       integer(c_size_t), value :: blades
       real(c_double), dimension(*), intent(out) :: blade_loads
       integer(c_int) :: status
     end function vbm_model_rotor_line_elements

     function vbm_record_column_name(column) bind(c, name="vbm_record_column_name") result(name)
       import :: c_ptr, c_size_t
       integer(c_size_t), value :: column
       type(c_ptr) :: name
     end function vbm_record_column_name

     function vbm_record_column_unit(column) bind(c, name="vbm_record_column_unit") result(unit)
       import :: c_ptr, c_size_t
       integer(c_size_t), value :: column
       type(c_ptr) :: unit
     end function vbm_record_column_unit
  end interface

contains

  !> `s` without trailing blanks, NUL-terminated, for passing to vbm.
  function vbm_c_string(s) result(c)
    character(len=*), intent(in) :: s
    character(kind=c_char, len=len_trim(s) + 1) :: c
    c = trim(s) // c_null_char
  end function vbm_c_string

  !> The 1-based index, in a row of vbm_model_rotor_records, of the record column `name`
  !> (e.g. "dt"); 0 if there is none.
  function vbm_record_column(name) result(column)
    character(len=*), intent(in) :: name
    integer :: column, k, i
    type(c_ptr) :: p
    character(kind=c_char), pointer :: chars(:)
    column = 0
    do k = 0, int(VBM_RECORD_COLUMNS) - 1
       p = vbm_record_column_name(int(k, c_size_t))
       if (.not. c_associated(p)) exit
       call c_f_pointer(p, chars, [len(name) + 1])
       ! Compare up to the name's end and the C string's NUL, reading nothing past the NUL.
       do i = 1, len(name)
          if (chars(i) == c_null_char .or. chars(i) /= name(i:i)) exit
       end do
       if (i > len(name)) then
          if (chars(i) == c_null_char) then
             column = k + 1
             return
          end if
       end if
    end do
  end function vbm_record_column

  !> The model's run-time state (vbm_model_save_state) as a Fortran string, for the host's
  !> checkpoint; `status` is the call's status.
  subroutine vbm_save_state(m, state, status)
    type(c_ptr), intent(in) :: m
    character(len=:), allocatable, intent(out) :: state
    integer(c_int), intent(out) :: status
    character(kind=c_char), allocatable, target :: buf(:)
    integer(c_size_t) :: needed, written, i
    status = vbm_model_save_state(m, c_null_ptr, 0_c_size_t, needed)
    if (status /= VBM_OK) return
    allocate(buf(needed))
    status = vbm_model_save_state(m, c_loc(buf), needed, written)
    if (status /= VBM_OK) return
    allocate(character(len=needed - 1) :: state)
    do i = 1, needed - 1
       state(i:i) = buf(i)
    end do
  end subroutine vbm_save_state

  !> Puts back a state from vbm_save_state (vbm_model_restore_state); returns the status.
  function vbm_restore_state(m, state) result(status)
    type(c_ptr), intent(in) :: m
    character(len=*), intent(in) :: state
    integer(c_int) :: status
    status = vbm_model_restore_state(m, state // c_null_char)
  end function vbm_restore_state

  !> Changes rotor `rotor` (0-based) from the JSON `update` of its run-time keys
  !> (vbm_model_update_rotor); returns the status.
  function vbm_update_rotor(m, rotor, update) result(status)
    type(c_ptr), intent(in) :: m
    integer(c_size_t), intent(in) :: rotor
    character(len=*), intent(in) :: update
    integer(c_int) :: status
    status = vbm_model_update_rotor(m, rotor, update // c_null_char)
  end function vbm_update_rotor

  !> The message of the calling thread's last failure.
  function vbm_error_message() result(message)
    character(len=:), allocatable :: message
    character(kind=c_char) :: buf(4096)
    integer(c_size_t) :: length, i
    length = vbm_last_error_message(buf, int(size(buf), c_size_t))
    length = min(length, int(size(buf) - 1, c_size_t))
    allocate(character(len=length) :: message)
    do i = 1, length
       message(i:i) = buf(i)
    end do
  end function vbm_error_message
end module vbm

! The C host of examples/c in Fortran 2003, through the vbm module (include/vbm.f90).
!
!   gfortran -Jbuild include/vbm.f90 examples/fortran/host.f90 -Ltarget/release -lvbm -o host_f
program host
  use, intrinsic :: iso_c_binding
  use vbm
  implicit none
  integer, parameter :: nx = 48, ny = 48, nz = 4
  integer(c_size_t), parameter :: n = nx * ny * nz
  real(c_double), parameter :: h = 0.05d0
  real(c_double), allocatable, target :: centres(:), volumes(:), velocity(:), source(:), implicit(:)
  real(c_double), allocatable :: vertices(:)
  integer(c_size_t), allocatable :: cell_faces(:), face_nodes(:), nodes(:), disk_cells(:)
  real(c_double), allocatable :: disk_velocity(:), disk_source(:)
  real(c_double), allocatable, target :: disk_implicit(:)
  integer(c_size_t) :: n_vertices, n_faces, n_nodes, f, m, d, rows
  real(c_double), allocatable :: records(:), forces(:)
  type(c_ptr) :: model
  type(vbm_rotor_state) :: state
  character(len=512) :: config
  character(len=:), allocatable :: saved
  integer(c_int) :: status
  integer :: i, j, k, c, iteration, step, dt_column
  real(c_double) :: mean_thrust

  if (command_argument_count() >= 1) then
     call get_command_argument(1, config)
  else
     config = "examples/host_rotor.json"
  end if
  allocate(centres(3 * n), volumes(n), velocity(3 * n), source(3 * n), implicit(n))
  c = 0
  do k = 0, nz - 1
     do j = 0, ny - 1
        do i = 0, nx - 1
           centres(3 * c + 1) = -1.2d0 + (i + 0.5d0) * h
           centres(3 * c + 2) = -1.2d0 + (j + 0.5d0) * h
           centres(3 * c + 3) = -0.1d0 + (k + 0.5d0) * h
           volumes(c + 1) = h * h * h
           velocity(3 * c + 1 : 3 * c + 3) = [0.0d0, 0.0d0, -2.0d0]
           c = c + 1
        end do
     end do
  end do

  call check(vbm_model_create_from_file(vbm_c_string(config), model), "vbm_model_create_from_file")
  call check(vbm_model_set_cells(model, n, centres, volumes), "vbm_model_set_cells")

  ! The same cells as polyhedra, as a host with a general mesh registers them for floating disks
  ! (this rotor is embedded and does not need them): 6 faces of 4 vertices per hexahedron, CSR
  ! offsets and 0-based indices as in C.
  n_vertices = (nx + 1) * (ny + 1) * (nz + 1)
  n_faces = 6 * n
  n_nodes = 4 * n_faces
  allocate(vertices(3 * n_vertices), cell_faces(n + 1), face_nodes(n_faces + 1), nodes(n_nodes))
  do k = 0, nz
     do j = 0, ny
        do i = 0, nx
           vertices(3 * vertex(i, j, k) + 1 : 3 * vertex(i, j, k) + 3) = &
                [-1.2d0 + i * h, -1.2d0 + j * h, -0.1d0 + k * h]
        end do
     end do
  end do
  c = 0
  f = 0
  do k = 0, nz - 1
     do j = 0, ny - 1
        do i = 0, nx - 1
           cell_faces(c + 1) = f
           call face(vertex(i, j, k), vertex(i, j + 1, k), vertex(i, j + 1, k + 1), vertex(i, j, k + 1))
           call face(vertex(i + 1, j, k), vertex(i + 1, j + 1, k), vertex(i + 1, j + 1, k + 1), &
                vertex(i + 1, j, k + 1))
           call face(vertex(i, j, k), vertex(i + 1, j, k), vertex(i + 1, j, k + 1), vertex(i, j, k + 1))
           call face(vertex(i, j + 1, k), vertex(i + 1, j + 1, k), vertex(i + 1, j + 1, k + 1), &
                vertex(i, j + 1, k + 1))
           call face(vertex(i, j, k), vertex(i + 1, j, k), vertex(i + 1, j + 1, k), vertex(i, j + 1, k))
           call face(vertex(i, j, k + 1), vertex(i + 1, j, k + 1), vertex(i + 1, j + 1, k + 1), &
                vertex(i, j + 1, k + 1))
           c = c + 1
        end do
     end do
  end do
  cell_faces(n + 1) = f
  face_nodes(n_faces + 1) = 4 * f
  call check(vbm_model_set_cell_polyhedra(model, n, cell_faces, n_faces, face_nodes, n_nodes, nodes, &
       n_vertices, vertices), "vbm_model_set_cell_polyhedra")
  write (*, '(a, i0, a)') "polyhedra ", n, " registered"
  ! The sparse path: vbm names its disk cells (0-based) once, then each iteration the host
  ! gathers their velocity and scatters their sources (vbm_model_compute_sources is the dense
  ! call over every cell). Ask for the cells again after set_cells, a geometry or a pose change.
  call check(vbm_model_disk_cell_count(model, m), "vbm_model_disk_cell_count")
  allocate(disk_cells(m), disk_velocity(3 * m), disk_source(3 * m), disk_implicit(m))
  call check(vbm_model_disk_cells(model, disk_cells, m), "vbm_model_disk_cells")
  source = 0.0d0
  implicit = 0.0d0
  do iteration = 1, 10
     do d = 1, m
        c = int(disk_cells(d))
        disk_velocity(3 * d - 2 : 3 * d) = velocity(3 * c + 1 : 3 * c + 3)
     end do
     call check(vbm_model_compute_sources_sparse(model, m, disk_cells, disk_velocity, c_null_ptr, &
          disk_source, c_loc(disk_implicit)), "vbm_model_compute_sources_sparse")
     do d = 1, m
        c = int(disk_cells(d))
        source(3 * c + 1 : 3 * c + 3) = disk_source(3 * d - 2 : 3 * d)
        implicit(c + 1) = disk_implicit(d)
     end do
  end do
  write (*, '(a, i0, a, i0)') "disk_cells ", m, " of ", n
  call check(vbm_model_rotor_state_sized(model, 0_c_size_t, state, c_sizeof(state)), &
       "vbm_model_rotor_state_sized")
  write (*, '(a, es25.17e3)') "thrust ", state%thrust
  write (*, '(a, es25.17e3)') "torque ", state%torque
  write (*, '(a, es25.17e3)') "ct ", state%ct
  write (*, '(a, es25.17e3)') "collective ", state%collective_deg
  write (*, '(a, es25.17e3)') "disk_area ", state%disk_area
  write (*, '(a, es25.17e3)') "normal_z ", state%normal(3)
  write (*, '(a, es25.17e3)') "beta0 ", state%beta0_deg
  write (*, '(a, es25.17e3)') "h_force ", state%h_force
  write (*, '(a, es25.17e3)') "inflow ", state%inflow
  ! Since vbm 0.4: the rotor's per-cell records and the force on the blades of each cell.
  call check(vbm_model_rotor_cell_count(model, 0_c_size_t, rows), "vbm_model_rotor_cell_count")
  allocate(records(VBM_RECORD_COLUMNS * rows), forces(3 * rows))
  call check(vbm_model_rotor_records(model, 0_c_size_t, rows, records), "vbm_model_rotor_records")
  call check(vbm_model_rotor_cell_forces(model, 0_c_size_t, rows, forces), "vbm_model_rotor_cell_forces")
  ! The disk normal is +z: the thrust is the sum of the forces' z components.
  write (*, '(a, i0)') "records_rows ", rows
  write (*, '(a, es25.17e3)') "records_thrust ", sum(forces(3 : 3 * rows : 3))
  dt_column = vbm_record_column("dt")
  if (dt_column == 0) stop 1
  write (*, '(a, i0)') "records_positive_dt ", &
       count(records(dt_column : int(VBM_RECORD_COLUMNS) * int(rows) : int(VBM_RECORD_COLUMNS)) > 0.0_c_double)
  ! Since vbm 0.4, time (docs/theory/time.md): a pitch rate of 0.5 rad/s, 20 steps of 2 ms,
  ! with a restart after step 10: the state saved with the host's checkpoint, a new model made
  ! from the same configuration, its cells registered again and the state put back.
  call check(vbm_model_set_rotor_rates(model, 0_c_size_t, [0.0_c_double, 0.5_c_double, 0.0_c_double]), &
       "vbm_model_set_rotor_rates")
  do step = 1, 20
     if (step == 11) then
        call vbm_save_state(model, saved, status)
        call check(status, "vbm_save_state")
        call vbm_model_destroy(model)
        call check(vbm_model_create_from_file(vbm_c_string(config), model), "vbm_model_create_from_file")
        call check(vbm_model_set_cells(model, n, centres, volumes), "vbm_model_set_cells")
        call check(vbm_model_set_cell_polyhedra(model, n, cell_faces, n_faces, face_nodes, n_nodes, &
             nodes, n_vertices, vertices), "vbm_model_set_cell_polyhedra")
        call check(vbm_restore_state(model, saved), "vbm_restore_state")
        write (*, '(a, i0, a, i0)') "restarted_at_step ", step - 1, " state_bytes ", len(saved)
     end if
     call check(vbm_model_advance(model, 0.002_c_double), "vbm_model_advance")
     do d = 1, m
        c = int(disk_cells(d))
        disk_velocity(3 * d - 2 : 3 * d) = velocity(3 * c + 1 : 3 * c + 3)
     end do
     call check(vbm_model_compute_sources_sparse(model, m, disk_cells, disk_velocity, c_null_ptr, &
          disk_source, c_loc(disk_implicit)), "vbm_model_compute_sources_sparse")
  end do
  call check(vbm_model_rotor_state_sized(model, 0_c_size_t, state, c_sizeof(state)), &
       "vbm_model_rotor_state_sized")
  write (*, '(a, es25.17e3)') "time_beta0 ", state%beta0_deg
  write (*, '(a, es25.17e3)') "time_beta1c ", state%beta1c_deg
  write (*, '(a, es25.17e3)') "time_beta1s ", state%beta1s_deg
  write (*, '(a, es25.17e3)') "time_ct ", state%ct
  call vbm_model_destroy(model)

  ! Since vbm 0.4, run-time control (docs/integration/run-time-control.md): a new run steered
  ! by the host — a pitch, a new CT target, then the rotor speed trimmed to 250 N.
  call check(vbm_model_create_from_file(vbm_c_string(config), model), "vbm_model_create_from_file")
  call check(vbm_model_set_cells(model, n, centres, volumes), "vbm_model_set_cells")
  call iterate(10)
  call check(vbm_model_set_rotor_pitch(model, 0_c_size_t, [9.0_c_double, 0.0_c_double, 0.0_c_double]), &
       "vbm_model_set_rotor_pitch")
  call check(vbm_update_rotor(model, 0_c_size_t, &
       '{"trim": {"target": {"ct": 0.005}, "update_frequency": 1, "tolerance": 1e-9}}'), "vbm_update_rotor")
  call iterate(12)
  call check(vbm_model_rotor_state_sized(model, 0_c_size_t, state, c_sizeof(state)), &
       "vbm_model_rotor_state_sized")
  write (*, '(a, es25.17e3)') "control_ct ", state%ct
  write (*, '(a, es25.17e3)') "control_collective ", state%collective_deg
  status = vbm_update_rotor(model, 0_c_size_t, '{"trim": {"controls": ["rpm"]}}')
  if (index(vbm_error_message(), "trim.target.ct") > 0) then
     write (*, '(a, i0, a)') "refused_update ", status, " names trim.target.ct"
  else
     write (*, '(a, i0, 2a)') "refused_update ", status, " ", vbm_error_message()
  end if
  call check(vbm_model_set_rotor_speed(model, 0_c_size_t, 1000.0_c_double), "vbm_model_set_rotor_speed")
  call check(vbm_update_rotor(model, 0_c_size_t, &
       '{"trim": {"mode": "thrust", "controls": ["rpm"], "target": {"thrust": 250}}}'), "vbm_update_rotor")
  call iterate(12)
  call check(vbm_model_rotor_state_sized(model, 0_c_size_t, state, c_sizeof(state)), &
       "vbm_model_rotor_state_sized")
  write (*, '(a, es25.17e3)') "control_thrust ", state%thrust
  write (*, '(a, es25.17e3)') "control_rpm ", state%rpm
  call vbm_model_destroy(model)

  ! Since vbm 0.5, an actuator line (docs/theory/actuator-line.md): each blade at its own
  ! azimuth, 24 steps of 1 ms, each advanced before its sources.
  call check(vbm_model_create_from_file(vbm_c_string("examples/host_line.json"), model), &
       "vbm_model_create_from_file (line)")
  call check(vbm_model_set_cells(model, n, centres, volumes), "vbm_model_set_cells (line)")
  mean_thrust = 0.0d0
  do step = 1, 24
     call check(vbm_model_advance(model, 0.001_c_double), "vbm_model_advance (line)")
     call iterate(1)
     call check(vbm_model_rotor_state_sized(model, 0_c_size_t, state, c_sizeof(state)), &
          "vbm_model_rotor_state_sized (line)")
     mean_thrust = mean_thrust + state%thrust / 24.0d0
  end do
  write (*, '(a, es25.17e3)') "line_thrust ", state%thrust
  write (*, '(a, es25.17e3)') "line_mean_thrust ", mean_thrust
  write (*, '(a, es25.17e3)') "line_source_z ", sum(source(3::3) * volumes)
  call vbm_model_destroy(model)

contains

  ! `count` dense evaluations on the host's velocity.
  subroutine iterate(count)
    integer, intent(in) :: count
    integer :: i_call
    do i_call = 1, count
       call check(vbm_model_compute_sources(model, n, velocity, c_null_ptr, source, c_null_ptr), &
            "vbm_model_compute_sources")
    end do
  end subroutine iterate

  ! The 0-based index of lattice vertex (i, j, k).
  integer(c_size_t) function vertex(i, j, k)
    integer, intent(in) :: i, j, k
    vertex = i + (nx + 1) * (j + (ny + 1) * k)
  end function vertex

  ! Appends the face with the vertex loop (a, b, c, d).
  subroutine face(a, b, c, d)
    integer(c_size_t), intent(in) :: a, b, c, d
    face_nodes(f + 1) = 4 * f
    nodes(4 * f + 1 : 4 * f + 4) = [a, b, c, d]
    f = f + 1
  end subroutine face

  subroutine check(status, what)
    integer(c_int), intent(in) :: status
    character(len=*), intent(in) :: what
    if (status /= VBM_OK) then
       write (*, '(4a)') what, " failed: ", vbm_error_message()
       error stop 1
    end if
  end subroutine check
end program host

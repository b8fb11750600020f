! The C API from Fortran through the raf_insitu module (bind(C)): a 10 x 8 x 6 field split
! along z into blocks without shared points, one good step, one refused step (wrong array
! length: the message and code come back), one more good step of the same field declared with
! the axes reversed, w(k, j, i), passed z fastest (check_fortran_store.py then finds steps 1 and
! 3 equal). Run on 2 ranks; argument: the store to write.
program fortran_example
  use, intrinsic :: iso_c_binding
  use raf_insitu
  implicit none
  include 'mpif.h'
  integer, parameter :: nx = 10, ny = 8, nz = 6
  integer :: ierr, rank, nranks, k0, k1, i, j, k, failures
  integer(c_int) :: rc
  real(c_double), allocatable, target :: v(:, :, :), w(:, :, :)
  type(raf_insitu_array), target :: arrays(1)
  type(raf_insitu_block) :: block
  type(raf_insitu_stats) :: stats
  character(len=4096) :: store
  character(kind=c_char), target, save :: cname(2)

  call MPI_INIT(ierr)
  call MPI_COMM_RANK(MPI_COMM_WORLD, rank, ierr)
  call MPI_COMM_SIZE(MPI_COMM_WORLD, nranks, ierr)
  call get_command_argument(1, store)
  failures = 0

  rc = raf_insitu_initialize(MPI_COMM_WORLD, '{"mode": "native", "output": "' // trim(store) // &
       '", "size": [20, 16], "bins": 6, "overwrite": true, "report": false}')
  call expect(rc, RAF_INSITU_OK, "initialize")

  k0 = rank * nz / nranks
  k1 = (rank + 1) * nz / nranks - 1
  allocate(v(0:nx - 1, 0:ny - 1, k0:k1), w(k0:k1, 0:ny - 1, 0:nx - 1))
  do k = k0, k1
    do j = 0, ny - 1
      do i = 0, nx - 1
        v(i, j, k) = sin(0.6d0 * i) * cos(0.4d0 * j) + 0.2d0 * k
        w(k, j, i) = v(i, j, k)
      end do
    end do
  end do
  cname(1) = "v"
  cname(2) = c_null_char
  call raf_insitu_block_init(block)
  block%whole_extent = [0, nx - 1, 0, ny - 1, 0, nz - 1]
  block%extent = [0, nx - 1, 0, ny - 1, k0, k1]
  arrays(1)%name = c_loc(cname)
  arrays(1)%type = RAF_INSITU_FLOAT64
  arrays(1)%components = 1
  arrays(1)%data = c_loc(v)
  arrays(1)%num_tuples = size(v, kind=c_int64_t)
  block%num_arrays = 1
  block%arrays = c_loc(arrays)

  rc = raf_insitu_execute(1_c_int64_t, 0.1d0, block)
  call expect(rc, RAF_INSITU_OK, "execute")
  arrays(1)%num_tuples = size(v, kind=c_int64_t) - 1
  rc = raf_insitu_execute(2_c_int64_t, 0.2d0, block)
  call expect(rc, RAF_INSITU_ERROR_ARRAY, "wrong length refused")
  if (index(raf_insitu_last_error(), "tuples, but the block's memory box") == 0) then
    failures = failures + 1
  end if
  arrays(1)%num_tuples = size(v, kind=c_int64_t)
  arrays(1)%data = c_loc(w)
  block%memory_layout = RAF_INSITU_Z_FASTEST
  rc = raf_insitu_execute(3_c_int64_t, 0.3d0, block)
  call expect(rc, RAF_INSITU_OK, "execute again")
  rc = raf_insitu_record("simulation_s", 0.01d0)
  rc = raf_insitu_get_stats(stats)
  if (stats%triggered /= 2) failures = failures + 1
  rc = raf_insitu_finalize()
  call expect(rc, RAF_INSITU_OK, "finalize")

  call MPI_ALLREDUCE(MPI_IN_PLACE, failures, 1, MPI_INTEGER, MPI_SUM, MPI_COMM_WORLD, ierr)
  if (rank == 0) print '(a, i0, a)', "fortran_example: ", failures, " failure(s)"
  call MPI_FINALIZE(ierr)
  if (failures /= 0) stop 1

contains
  subroutine expect(got, want, what)
    integer(c_int), intent(in) :: got, want
    character(len=*), intent(in) :: what
    if (got /= want) then
      print '(a, a, a, a, a, a)', "FAIL ", what, ": ", raf_insitu_status_name(got), " ", &
        raf_insitu_last_error()
      failures = failures + 1
    else if (rank == 0) then
      print '(a, a, a, a, a, a)', "ok   ", what, ": ", raf_insitu_status_name(got), " ", &
        raf_insitu_last_error()
    end if
  end subroutine
end program

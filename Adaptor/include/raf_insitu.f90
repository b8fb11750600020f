! RAF in situ from Fortran: the C API of raf_insitu.h through bind(C).
!
!   use raf_insitu
!   type(raf_insitu_block) :: block
!   type(raf_insitu_array), target :: arrays(1)
!   character(kind=c_char), target :: vname(2) = ["v", c_null_char]
!   ierr = raf_insitu_initialize(MPI_COMM_WORLD, "raf.json")   ! Fortran communicator handle
!   call raf_insitu_block_init(block)
!   block%extent = [i0, i1, j0, j1, k0, k1]                     ! global, 0-based, inclusive
!   block%whole_extent = [0, nx - 1, 0, ny - 1, 0, nz - 1]
!   arrays(1)%name = c_loc(vname)                               ! NUL-terminated
!   arrays(1)%type = RAF_INSITU_FLOAT64
!   arrays(1)%components = 1
!   arrays(1)%data = c_loc(v)                                   ! v(i, j, k): x fastest, as C
!   arrays(1)%num_tuples = size(v, kind=c_int64_t)
!   block%num_arrays = 1
!   block%arrays = c_loc(arrays)
!   ierr = raf_insitu_execute(int(step, c_int64_t), t, block)
!   ierr = raf_insitu_finalize()
!
! Fortran arrays are column-major, so v(i, j, k) with i the x index is exactly the C layout
! "x fastest" (the default). An array declared v(k, j, i) (z fastest) is passed as it is with
! block%memory_layout = RAF_INSITU_Z_FASTEST; extents, ghost layers and cameras stay in x, y, z.
! Compile this file with the simulation (it is a module source, not a library).
module raf_insitu
  use, intrinsic :: iso_c_binding
  implicit none
  private

  integer(c_int), parameter, public :: RAF_INSITU_OK = 0
  integer(c_int), parameter, public :: RAF_INSITU_ERROR_STATE = 1
  integer(c_int), parameter, public :: RAF_INSITU_ERROR_CONFIG = 2
  integer(c_int), parameter, public :: RAF_INSITU_ERROR_NULL = 3
  integer(c_int), parameter, public :: RAF_INSITU_ERROR_EXTENT = 4
  integer(c_int), parameter, public :: RAF_INSITU_ERROR_OVERLAP = 5
  integer(c_int), parameter, public :: RAF_INSITU_ERROR_ARRAY = 6
  integer(c_int), parameter, public :: RAF_INSITU_ERROR_TYPE = 7
  integer(c_int), parameter, public :: RAF_INSITU_ERROR_GEOMETRY = 8
  integer(c_int), parameter, public :: RAF_INSITU_ERROR_COMPUTE = 9
  integer(c_int), parameter, public :: RAF_INSITU_ERROR_WRITE = 10
  integer(c_int), parameter, public :: RAF_INSITU_ERROR_CATALYST = 11
  integer(c_int), parameter, public :: RAF_INSITU_ERROR_MPI = 12

  integer(c_int), parameter, public :: RAF_INSITU_INT8 = 1
  integer(c_int), parameter, public :: RAF_INSITU_UINT8 = 2
  integer(c_int), parameter, public :: RAF_INSITU_INT16 = 3
  integer(c_int), parameter, public :: RAF_INSITU_UINT16 = 4
  integer(c_int), parameter, public :: RAF_INSITU_INT32 = 5
  integer(c_int), parameter, public :: RAF_INSITU_UINT32 = 6
  integer(c_int), parameter, public :: RAF_INSITU_INT64 = 7
  integer(c_int), parameter, public :: RAF_INSITU_UINT64 = 8
  integer(c_int), parameter, public :: RAF_INSITU_FLOAT32 = 9
  integer(c_int), parameter, public :: RAF_INSITU_FLOAT64 = 10

  ! block%memory_layout: v(i, j, k) (x fastest, Fortran's own order for an (x, y, z) array) or
  ! v(k, j, i) (z fastest, an array declared with the axes reversed, as C codes store them)
  integer(c_int), parameter, public :: RAF_INSITU_X_FASTEST = 0
  integer(c_int), parameter, public :: RAF_INSITU_Z_FASTEST = 1

  ! struct raf_insitu_array
  type, bind(C), public :: raf_insitu_array
    type(c_ptr) :: name = c_null_ptr
    integer(c_int) :: type = 0
    integer(c_int) :: components = 1
    type(c_ptr) :: data = c_null_ptr
    integer(c_int64_t) :: num_tuples = 0
  end type

  ! struct raf_insitu_block
  type, bind(C), public :: raf_insitu_block
    real(c_double) :: origin(3) = 0.0_c_double
    real(c_double) :: spacing(3) = 1.0_c_double
    integer(c_int) :: extent(6) = [0, -1, 0, -1, 0, -1]
    integer(c_int) :: whole_extent(6) = [0, -1, 0, -1, 0, -1]
    integer(c_int) :: ghost_layers(6) = 0
    integer(c_int) :: num_arrays = 0
    type(c_ptr) :: arrays = c_null_ptr
    integer(c_int) :: memory_layout = RAF_INSITU_X_FASTEST
    integer(c_int) :: ghosts_current = 0
  end type

  ! struct raf_insitu_stats
  type, bind(C), public :: raf_insitu_stats
    integer(c_int64_t) :: calls, triggered, entries
    real(c_double) :: idle_s, total_s, exchange_s, sampling_s, compositing_s, gather_s, write_s
    real(c_double) :: entry_bytes
  end type

  interface
    subroutine raf_insitu_block_init(block) bind(C, name="raf_insitu_block_init")
      import :: raf_insitu_block
      type(raf_insitu_block), intent(inout) :: block
    end subroutine

    integer(c_int) function c_initialize_f(comm, config) bind(C, name="raf_insitu_initialize_f")
      import :: c_int, c_char
      integer(c_int), value :: comm
      character(kind=c_char), dimension(*), intent(in) :: config
    end function

    integer(c_int) function raf_insitu_is_triggered(step) bind(C, name="raf_insitu_is_triggered")
      import :: c_int, c_int64_t
      integer(c_int64_t), value :: step
    end function

    integer(c_int) function raf_insitu_execute(step, time, block) bind(C, name="raf_insitu_execute")
      import :: c_int, c_int64_t, c_double, raf_insitu_block
      integer(c_int64_t), value :: step
      real(c_double), value :: time
      type(raf_insitu_block), intent(in) :: block
    end function

    integer(c_int) function c_record(name, value) bind(C, name="raf_insitu_record")
      import :: c_int, c_char, c_double
      character(kind=c_char), dimension(*), intent(in) :: name
      real(c_double), value :: value
    end function

    integer(c_int) function raf_insitu_finalize() bind(C, name="raf_insitu_finalize")
      import :: c_int
    end function

    type(c_ptr) function c_last_error() bind(C, name="raf_insitu_last_error")
      import :: c_ptr
    end function

    type(c_ptr) function c_status_name(status) bind(C, name="raf_insitu_status_name")
      import :: c_ptr, c_int
      integer(c_int), value :: status
    end function

    integer(c_int) function raf_insitu_get_stats(stats) bind(C, name="raf_insitu_get_stats")
      import :: c_int, raf_insitu_stats
      type(raf_insitu_stats), intent(out) :: stats
    end function

    integer(c_size_t) function c_strlen(s) bind(C, name="strlen")
      import :: c_size_t, c_ptr
      type(c_ptr), value :: s
    end function
  end interface

  public :: raf_insitu_block_init, raf_insitu_initialize, raf_insitu_is_triggered
  public :: raf_insitu_execute, raf_insitu_record, raf_insitu_finalize
  public :: raf_insitu_last_error, raf_insitu_status_name, raf_insitu_get_stats

contains

  !> raf_insitu_initialize with a Fortran communicator handle and a Fortran string.
  integer(c_int) function raf_insitu_initialize(comm, config)
    integer, intent(in) :: comm
    character(len=*), intent(in) :: config
    raf_insitu_initialize = c_initialize_f(int(comm, c_int), trim(config) // c_null_char)
  end function

  integer(c_int) function raf_insitu_record(name, value)
    character(len=*), intent(in) :: name
    real(c_double), intent(in) :: value
    raf_insitu_record = c_record(trim(name) // c_null_char, value)
  end function

  function from_c(p) result(s)
    type(c_ptr), intent(in) :: p
    character(len=:), allocatable :: s
    character(kind=c_char), pointer :: chars(:)
    integer :: n, i
    if (.not. c_associated(p)) then
      s = ""
      return
    end if
    n = int(c_strlen(p))
    call c_f_pointer(p, chars, [n])
    allocate(character(len=n) :: s)
    do i = 1, n
      s(i:i) = chars(i)
    end do
  end function

  !> The message of the last failure ("" after success).
  function raf_insitu_last_error() result(s)
    character(len=:), allocatable :: s
    s = from_c(c_last_error())
  end function

  function raf_insitu_status_name(status) result(s)
    integer(c_int), intent(in) :: status
    character(len=:), allocatable :: s
    s = from_c(c_status_name(status))
  end function
end module raf_insitu

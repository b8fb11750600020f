/*
 * RAF in situ: ray attenuation function stores written while a simulation runs.
 *
 * A C API (usable from C, C++ and, through bind(C), Fortran: see raf_insitu.f90) that an MPI
 * simulation calls with its own domain decomposition:
 *
 *     raf_insitu_initialize(MPI_COMM_WORLD, "raf.json");      // once, after MPI_Init
 *     for (step = 0; ...; ++step) {
 *         ... advance the simulation ...
 *         raf_insitu_execute(step, time, &block);             // every step (cheap when the
 *     }                                                       // configuration skips it)
 *     raf_insitu_finalize();                                  // before MPI_Finalize
 *
 * All three are collective over the communicator given to raf_insitu_initialize. They never
 * abort the simulation: every failure returns a non-zero RAF_INSITU_* code, the same on every
 * rank, and raf_insitu_last_error() gives the message (naming the failing ranks). After a
 * failed execute the adaptor is still usable for the next step.
 *
 * The configuration (a JSON file, or the JSON text itself when it starts with '{'; see
 * docs/insitu.md) chooses the path: "catalyst" (ParaView Catalyst, legacy vtkCPProcessor
 * running Python/catalyst/raf_pipeline.py) or "native" (no Python: the distributed RAF and the
 * C++ store writer directly). Both write the same store. It is checked completely by
 * raf_insitu_initialize: a bad configuration fails there, not at step 1000.
 *
 * CMake:  find_package(RAF REQUIRED)  target_link_libraries(sim PRIVATE RAF::insitu)
 */
#ifndef RAF_INSITU_H
#define RAF_INSITU_H

#include <mpi.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(__GNUC__)
#  define RAF_INSITU_API __attribute__((visibility("default")))
#else
#  define RAF_INSITU_API
#endif

/* Return codes. Every function returns RAF_INSITU_OK (0) or one of these. */
enum raf_insitu_status
{
  RAF_INSITU_OK = 0,
  RAF_INSITU_ERROR_STATE = 1,       /* not initialized, initialized twice, after finalize */
  RAF_INSITU_ERROR_CONFIG = 2,      /* the configuration: unreadable, not JSON, bad key or value */
  RAF_INSITU_ERROR_NULL = 3,        /* a null pointer: block, arrays, array data or name */
  RAF_INSITU_ERROR_EXTENT = 4,      /* an extent outside the whole extent, inverted, empty... */
  RAF_INSITU_ERROR_OVERLAP = 5,     /* blocks hold the same cells twice, or leave gaps */
  RAF_INSITU_ERROR_ARRAY = 6,       /* no such array, wrong length, bad component count */
  RAF_INSITU_ERROR_TYPE = 7,        /* unknown array type */
  RAF_INSITU_ERROR_GEOMETRY = 8,    /* origin/spacing not finite, spacing <= 0, ranks disagree */
  RAF_INSITU_ERROR_COMPUTE = 9,     /* the RAF computation failed (message says why) */
  RAF_INSITU_ERROR_WRITE = 10,      /* the store could not be written */
  RAF_INSITU_ERROR_CATALYST = 11,   /* Catalyst / Python failed (message says why) */
  RAF_INSITU_ERROR_MPI = 12         /* an MPI call failed */
};

/* Types of array values. 0 is not a type (an uninitialised struct is refused). */
enum raf_insitu_type
{
  RAF_INSITU_INT8 = 1,
  RAF_INSITU_UINT8 = 2,
  RAF_INSITU_INT16 = 3,
  RAF_INSITU_UINT16 = 4,
  RAF_INSITU_INT32 = 5,
  RAF_INSITU_UINT32 = 6,
  RAF_INSITU_INT64 = 7,
  RAF_INSITU_UINT64 = 8,
  RAF_INSITU_FLOAT32 = 9,
  RAF_INSITU_FLOAT64 = 10
};

/* How a block's arrays are laid out in memory over its memory box (the point extent grown by
 * the ghost layers). Only the order of the values changes: extents, ghost layers, origin,
 * spacing and the configuration's cameras stay in the simulation's own x, y, z. */
enum raf_insitu_layout
{
  RAF_INSITU_X_FASTEST = 0, /* x fastest, then y, then z: v[i + nx * (j + ny * k)]; Fortran's
                               v(i, j, k); the default (0, so a zeroed block means it) */
  RAF_INSITU_Z_FASTEST = 1  /* z fastest, then y, then x: v[k + nz * (j + ny * i)]; C's
                               v[i][j][k], numpy's C order of an (x, y, z) array */
};

/* One named point array of a block. Values are stored in the block's memory_layout (x fastest
 * unless the block says otherwise) over the block's memory box (its point extent grown by the
 * ghost layers), `components` values per point, interleaved. */
typedef struct raf_insitu_array
{
  const char* name;       /* NUL-terminated */
  int type;               /* enum raf_insitu_type */
  int components;         /* >= 1 */
  const void* data;
  int64_t num_tuples;     /* points the buffer holds: must equal the memory box's point count */
} raf_insitu_array;

/* This rank's piece of the regular grid. Point (i, j, k) (global indices) lies at
 * origin + spacing * (i, j, k). The blocks of all ranks must tile the whole extent, either
 * sharing their boundary points (as ParaView pieces do) or not (each point in exactly one block,
 * as most simulations store them: the missing layer between blocks is then exchanged). */
typedef struct raf_insitu_block
{
  double origin[3];
  double spacing[3];
  int extent[6];          /* this rank's points: i0 i1 j0 j1 k0 k1, inclusive, global indices */
  int whole_extent[6];    /* the whole grid, inclusive */
  int ghost_layers[6];    /* layers stored around `extent` in memory: -x +x -y +y -z +z (>= 0);
                             their values are ignored unless ghosts_current says otherwise
                             (ghosts may be stale after a step) */
  int num_arrays;         /* >= 0; 0 (with extent empty: i1 < i0) means this rank holds nothing */
  const raf_insitu_array* arrays;
  int memory_layout;      /* enum raf_insitu_layout of every array of the block; a z-fastest
                             block is reordered once per rendered step (one copy of the array
                             without its ghosts), an x-fastest one without ghosts is read in
                             place */
  int ghosts_current;     /* 1: the ghost layers hold the current values of the neighbours'
                             points (a simulation that exchanges them after its update): an
                             x-fastest block with a ghost layer on every face that has a
                             neighbour is then read in place with its ghosts, and no boundary
                             layers are exchanged (native path, when every rank's block can).
                             0 (the default): ghost values are never read */
} raf_insitu_block;

/* Fills `block` with a neutral description (origin 0, spacing 1, empty extents, no ghosts, no
 * arrays, x fastest) to start from. */
RAF_INSITU_API void raf_insitu_block_init(raf_insitu_block* block);

/* Starts the adaptor on `comm` (duplicated; the adaptor's messages never mix with the
 * simulation's) with `config`: a path to a JSON file, or JSON text starting with '{', or NULL /
 * "" for $RAF_CATALYST_CONFIG (same forms) or the defaults. $RAF_CATALYST_<KEY> variables then
 * replace single keys (RAF_CATALYST_BINS=32), as for the Catalyst script. Collective. */
RAF_INSITU_API int raf_insitu_initialize(MPI_Comm comm, const char* config);

/* The same for Fortran: `comm` is a Fortran MPI handle (MPI_COMM_WORLD of mpif.h / mpi). */
RAF_INSITU_API int raf_insitu_initialize_f(MPI_Fint comm, const char* config);

/* Nonzero when `step` is one the configuration renders (frequency, start). Not collective;
 * lets a simulation skip preparing data on other steps. */
RAF_INSITU_API int raf_insitu_is_triggered(int64_t step);

/* Renders and stores the step if the configuration triggers it (else returns at once). The
 * block may change between calls (adaptive decompositions). Collective. The data is only read
 * during the call (zero-copy where the layout allows). */
RAF_INSITU_API int raf_insitu_execute(int64_t step, double time, const raf_insitu_block* block);

/* Adds `value` to the figure `name` of the current run, for the report (Table 1) printed and
 * stored at finalize: "simulation_s" (seconds of one simulation step), "raw_write_s" (seconds
 * of one raw-field write), "raw_bytes" (bytes of one raw-field write); any other name is kept
 * and reported as given. Each call is one sample; the report shows the mean (max over ranks).
 * Not collective. */
RAF_INSITU_API int raf_insitu_record(const char* name, double value);

/* Prints the report (rank 0, if the configuration's "report" is true), stores it in the store
 * (insitu_report.json and the index's "insitu" key), releases everything. Collective. */
RAF_INSITU_API int raf_insitu_finalize(void);

/* The message of the last failure on this rank ("" after success). Valid until the next call. */
RAF_INSITU_API const char* raf_insitu_last_error(void);

/* The symbolic name of a status code ("RAF_INSITU_ERROR_EXTENT"). */
RAF_INSITU_API const char* raf_insitu_status_name(int status);

/* Figures of the run so far (this rank; seconds summed over triggered steps). */
typedef struct raf_insitu_stats
{
  int64_t calls;            /* execute calls */
  int64_t triggered;        /* of which rendered */
  int64_t entries;          /* entries written (views x triggered steps) */
  double idle_s;            /* time in execute on steps not triggered */
  double total_s;           /* time in execute on triggered steps */
  double exchange_s;        /* boundary exchange */
  double sampling_s;        /* IAF construction (ray marching of the local block) */
  double compositing_s;     /* IAF compositing (2-3 swap or the configured strategy) */
  double gather_s;          /* gathering the image rows to rank 0 */
  double write_s;           /* writing the entries (rank 0; the others wait for it) */
  double entry_bytes;       /* bytes of the entries written */
} raf_insitu_stats;

RAF_INSITU_API int raf_insitu_get_stats(raf_insitu_stats* stats);

#ifdef __cplusplus
}
#endif

#endif

/*
 * The C API refuses bad configurations at initialize and bad block descriptions at execute,
 * with a clear message and the same error code on every rank, and the simulation goes on:
 * after each refused step a good one succeeds. Run on 3 ranks (mpiexec -np 3), with the
 * directory for the store as argument.
 */
#include "raf_insitu.h"

#include <mpi.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int rank, size, failures;

/* `rc` must be `want` on every rank, and the message contain `text`. */
static void expect(int rc, int want, const char* text, const char* what)
{
  int lo = rc, hi = rc;
  const char* msg = raf_insitu_last_error();
  MPI_Allreduce(MPI_IN_PLACE, &lo, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(MPI_IN_PLACE, &hi, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  if (lo != hi)
  {
    if (rank == 0)
      fprintf(stderr, "FAIL %s: ranks returned different codes (%d..%d)\n", what, lo, hi);
    ++failures;
    return;
  }
  if (rc != want || (text && !strstr(msg, text)))
  {
    fprintf(stderr, "FAIL %s (rank %d): got %s \"%s\", wanted %s containing \"%s\"\n", what, rank,
      raf_insitu_status_name(rc), msg, raf_insitu_status_name(want), text ? text : "");
    ++failures;
  }
  else if (rank == 0)
  {
    printf("ok   %-34s %-26s %s\n", what, raf_insitu_status_name(rc), msg);
  }
}

/* Whole extent [0, 15] x [0, 11] x [0, 9], split along x into `size` disjoint slabs. */
#define NX 16
#define NY 12
#define NZ 10
static float field[NX * NY * NZ];

static void good_block(raf_insitu_block* b, raf_insitu_array* a)
{
  int x0 = rank * NX / size, x1 = (rank + 1) * NX / size - 1;
  raf_insitu_block_init(b);
  b->whole_extent[0] = 0;
  b->whole_extent[1] = NX - 1;
  b->whole_extent[2] = 0;
  b->whole_extent[3] = NY - 1;
  b->whole_extent[4] = 0;
  b->whole_extent[5] = NZ - 1;
  b->extent[0] = x0;
  b->extent[1] = x1;
  b->extent[2] = 0;
  b->extent[3] = NY - 1;
  b->extent[4] = 0;
  b->extent[5] = NZ - 1;
  a->name = "v";
  a->type = RAF_INSITU_FLOAT32;
  a->components = 1;
  a->data = field;
  a->num_tuples = (int64_t)(x1 - x0 + 1) * NY * NZ;
  b->num_arrays = 1;
  b->arrays = a;
}

int main(int argc, char** argv)
{
  char config[4096], bad[4096];
  raf_insitu_block b;
  raf_insitu_array a;
  int64_t step = 0;
  int i, good = 0, rc_distinct;
  raf_insitu_stats st;

  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  if (argc < 2)
  {
    fprintf(stderr, "usage: insitu_errors STORE_DIRECTORY\n");
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  for (i = 0; i < NX * NY * NZ; ++i)
    field[i] = (float)(i % 97) / 97.0f;

  expect(raf_insitu_execute(0, 0.0, NULL), RAF_INSITU_ERROR_STATE, "not initialized",
    "execute before initialize");

  /* --- configurations with errors fail at initialize */
  {
    const char* cases[][3] = {
      { "{\"bins\": 0}", "'bins' must be an integer in 1..256", "bins 0" },
      { "{\"bogus\": 1, \"bins\": 8}", "unknown key(s) 'bogus'", "unknown key" },
      { "{\"bins\": ", "not valid JSON", "truncated JSON" },
      { "/nonexistent/raf.json", "cannot read the configuration file", "missing file" },
      { "{\"opacity\": \"/nonexistent/tf.json\"}", "does not exist", "missing opacity file" },
      { "{\"opacity\": [[0, 0.5], [-1, 1]]}", "sorted", "unsorted opacity" },
      { "{\"output\": \"/nonexistent/dir/x.raf\"}", "directory /nonexistent/dir does not exist",
        "output directory" },
      { "{\"cameras\": [{\"position\": [0, 0, 0], \"focal_point\": [0, 0, 0], \"view_up\": [0, 1, 0]}]}",
        "position equals the focal point", "degenerate camera" },
      { "{\"encoding\": \"png16\", \"encoding_params\": {\"levels\": 3}}", "levels",
        "unknown encoding parameter" },
      { "{\"encoding\": \"jpeg\"}", "'encoding' must be one of", "unknown encoding" },
      { "{\"mode\": \"catalyst\", \"script\": \"/nonexistent/raf_pipeline.py\"}",
        "'script' /nonexistent/raf_pipeline.py does not exist", "missing script" },
      { "{\"mode\": \"python\"}", "'mode' must be 'catalyst' or 'native'", "unknown mode" },
      { "{\"frequency\": 0}", "'frequency' must be an integer >= 1", "frequency 0" },
      { "{\"size\": [64]}", "'size' must be [W, H]", "size" },
      { "{\"component\": \"norm\"}", "'component'", "component" },
      { "{\"views\": 3, \"cameras\": [{\"position\": [0, 0, 5], \"focal_point\": [0, 0, 0], "
        "\"view_up\": [0, 1, 0]}]}",
        "'views' cannot be combined", "views and cameras" },
    };
    for (i = 0; i < (int)(sizeof(cases) / sizeof(cases[0])); ++i)
      expect(raf_insitu_initialize(MPI_COMM_WORLD, cases[i][0]), RAF_INSITU_ERROR_CONFIG,
        cases[i][1], cases[i][2]);
    /* a configuration wrong on one rank only: every rank fails, the message names it */
    snprintf(bad, sizeof(bad), rank == 1 ? "{\"bins\": 300}" : "{\"bins\": 8}");
    expect(raf_insitu_initialize(MPI_COMM_WORLD, bad), RAF_INSITU_ERROR_CONFIG,
      size > 1 ? "rank 1: " : "'bins'", "bad on one rank");
  }

  snprintf(config, sizeof(config),
    "{\"mode\": \"native\", \"output\": \"%s/errors.raf\", \"array\": \"v\", \"bins\": 4, "
    "\"size\": [16, 12], \"overwrite\": true, \"report\": false}",
    argv[1]);
  expect(raf_insitu_initialize(MPI_COMM_WORLD, config), RAF_INSITU_OK, NULL, "initialize");
  expect(raf_insitu_initialize(MPI_COMM_WORLD, config), RAF_INSITU_ERROR_STATE,
    "already initialized", "initialize twice");

  good_block(&b, &a);
  expect(raf_insitu_execute(step++, 0.0, &b), RAF_INSITU_OK, NULL, "good block");
  ++good;

  /* --- bad blocks: refused on every rank, then a good step works */
#define BAD(code, text, what, change)                                                            \
  do                                                                                             \
  {                                                                                              \
    good_block(&b, &a);                                                                          \
    change;                                                                                      \
    expect(raf_insitu_execute(step++, 0.0, &b), code, text, what);                               \
    good_block(&b, &a);                                                                          \
    expect(raf_insitu_execute(step++, 0.0, &b), RAF_INSITU_OK, NULL, "  then a good block");     \
    ++good;                                                                                      \
  } while (0)

  {
    /* null block on the last rank */
    good_block(&b, &a);
    expect(raf_insitu_execute(step++, 0.0, rank == size - 1 ? NULL : &b), RAF_INSITU_ERROR_NULL,
      "the block is a null pointer", "null block");
  }
  BAD(RAF_INSITU_ERROR_EXTENT, "lies outside the whole extent", "extent outside whole extent",
    if (rank == size - 1) { b.extent[1] = NX + 3; a.num_tuples = (int64_t)(b.extent[1] - b.extent[0] + 1) * NY * NZ; });
  BAD(RAF_INSITU_ERROR_EXTENT, "needs at least 2 points", "flat whole extent",
    { b.whole_extent[5] = 0; b.extent[5] = 0; a.num_tuples = (int64_t)(b.extent[1] - b.extent[0] + 1) * NY; });
  if (size > 1)
  {
    BAD(RAF_INSITU_ERROR_OVERLAP, "overlap", "overlapping blocks",
      if (rank == 1) { b.extent[0] = 0; b.extent[1] = NX / size - 1; });
    BAD(RAF_INSITU_ERROR_OVERLAP, "leave gaps", "blocks leaving a gap",
      if (rank == size - 1) { b.extent[1] -= 1; a.num_tuples = (int64_t)(b.extent[1] - b.extent[0] + 1) * NY * NZ; });
    BAD(RAF_INSITU_ERROR_GEOMETRY, "different origin or spacing", "ranks disagree on origin",
      if (rank == 1) b.origin[0] = 0.5);
    BAD(RAF_INSITU_ERROR_ARRAY, "different forms", "ranks disagree on the type",
      if (rank == 1) a.type = RAF_INSITU_INT32);
  }
  BAD(RAF_INSITU_ERROR_NULL, "null data pointer", "null data pointer",
    if (rank == 0) a.data = NULL);
  BAD(RAF_INSITU_ERROR_NULL, "null name", "null array name", a.name = NULL);
  BAD(RAF_INSITU_ERROR_NULL, "arrays is a null pointer", "null arrays", b.arrays = NULL);
  BAD(RAF_INSITU_ERROR_ARRAY, "tuples, but the block's memory box", "wrong array length",
    if (rank == size - 1) a.num_tuples -= 1);
  BAD(RAF_INSITU_ERROR_ARRAY, "tuples, but the block's memory box", "ghost layers not counted",
    b.ghost_layers[0] = 1);
  BAD(RAF_INSITU_ERROR_TYPE, "unknown type 42", "unknown type", a.type = 42);
  BAD(RAF_INSITU_ERROR_TYPE, "unknown type 0", "type left at 0", a.type = 0);
  BAD(RAF_INSITU_ERROR_ARRAY, "has no array 'v' (arrays: w)", "array not in the block",
    a.name = "w");
  BAD(RAF_INSITU_ERROR_ARRAY, "needs at least 1", "zero components", a.components = 0);
  BAD(RAF_INSITU_ERROR_ARRAY, "memory_layout is 2; use RAF_INSITU_X_FASTEST (0) or "
    "RAF_INSITU_Z_FASTEST (1)", "unknown memory layout", b.memory_layout = 2);
  BAD(RAF_INSITU_ERROR_GEOMETRY, "every spacing must be > 0", "zero spacing", b.spacing[1] = 0.0);
  BAD(RAF_INSITU_ERROR_EXTENT, "ghost_layers must be >= 0", "negative ghosts",
    b.ghost_layers[3] = -1);
  BAD(RAF_INSITU_ERROR_EXTENT, "no rank holds any part", "every rank empty",
    { b.extent[1] = b.extent[0] - 1; a.num_tuples = 0; });

  if (size == 3)
  {
    /* Two distinct errors: one line each, naming the ranks that gave it and their extents
     * (slabs [0..4], [5..9], [10..15] along x); the code is the lowest failing rank's. */
    char line[512];
    good_block(&b, &a);
    if (rank == 0)
      a.data = NULL;
    else
      a.type = 42;
    rc_distinct = raf_insitu_execute(step, 0.0, &b);
    snprintf(line, sizeof(line), "step %lld: rank 0 (extent [0..4, 0..11, 0..9]): array 'v' has "
      "a null data pointer\nstep %lld: ranks 1 (extent [5..9, 0..11, 0..9]), 2 (extent [10..15, "
      "0..11, 0..9]): array 'v' has unknown type 42 (use RAF_INSITU_INT8 = 1 .. "
      "RAF_INSITU_FLOAT64 = 10)", (long long)step, (long long)step);
    expect(rc_distinct, RAF_INSITU_ERROR_NULL, line, "two distinct errors, two lines");
    if (strcmp(raf_insitu_last_error(), line) != 0)
    {
      fprintf(stderr, "FAIL two distinct errors (rank %d): exactly\n%s\nwanted, got\n%s\n", rank,
        line, raf_insitu_last_error());
      ++failures;
    }
    ++step;
    good_block(&b, &a);
    expect(raf_insitu_execute(step++, 0.0, &b), RAF_INSITU_OK, NULL, "  then a good block");
    ++good;
  }
  if (size > 1)
  {
    /* a rank without data (empty extent, no arrays) is fine: the others cover the grid */
    good_block(&b, &a);
    if (rank == size - 2)
    {
      b.extent[1] = NX - 1;
      a.num_tuples = (int64_t)(NX - b.extent[0]) * NY * NZ;
    }
    if (rank == size - 1)
    {
      b.extent[0] = 0;
      b.extent[1] = -1;
      b.num_arrays = 0;
      b.arrays = NULL;
    }
    expect(raf_insitu_execute(step++, 0.0, &b), RAF_INSITU_OK, NULL, "one rank empty");
    ++good;
  }
  expect(raf_insitu_record("simulation_s", 0.5), RAF_INSITU_OK, NULL, "record");
  expect(raf_insitu_record(NULL, 0.5), RAF_INSITU_ERROR_NULL, "null", "record without a name");
  expect(raf_insitu_get_stats(&st), RAF_INSITU_OK, NULL, "stats");
  if (st.triggered != good)
  {
    fprintf(stderr, "FAIL stats: %lld triggered steps, expected %d\n", (long long)st.triggered, good);
    ++failures;
  }
  if (rank == 0 && st.entries != good)
  {
    fprintf(stderr, "FAIL stats: %lld entries written, expected %d\n", (long long)st.entries, good);
    ++failures;
  }
  expect(raf_insitu_finalize(), RAF_INSITU_OK, NULL, "finalize");
  expect(raf_insitu_finalize(), RAF_INSITU_ERROR_STATE, "not initialized", "finalize twice");
  expect(raf_insitu_execute(step, 0.0, &b), RAF_INSITU_ERROR_STATE, "not initialized",
    "execute after finalize");

  MPI_Allreduce(MPI_IN_PLACE, &failures, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  if (rank == 0)
    printf("%s: %d failure(s), %d good steps written\n", failures ? "FAILED" : "passed", failures,
      good);
  MPI_Finalize();
  return failures ? 1 : 0;
}

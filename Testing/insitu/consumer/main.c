/* A minimal simulation using RAF::insitu through find_package(RAF): a 12^3 field split along z,
 * blocks without shared points, one triggered step into the store named by argv[1].
 *     consumer STORE [native|catalyst] [empty-last|empty-first]
 * With "empty-last" the last rank holds no data (empty extent, no arrays); with "empty-first"
 * rank 0 (the one writing the store) holds none. */
#include <string.h>
#include <raf_insitu.h>

#include <stdio.h>
#include <stdlib.h>
#include <math.h>

int main(int argc, char** argv)
{
  int rank, size, i, j, k, rc, z0, z1, parts, empty, none, part;
  char config[4096];
  double* v;
  raf_insitu_block b;
  raf_insitu_array a;
  MPI_Init(&argc, &argv);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  empty = argc > 3 && (!strcmp(argv[3], "empty-last") || !strcmp(argv[3], "empty-first")) &&
    size > 1;
  none = !empty ? -1 : (!strcmp(argv[3], "empty-last") ? size - 1 : 0); /* the empty rank */
  snprintf(config, sizeof(config),
    "{\"mode\": \"%s\", \"output\": \"%s\", \"size\": [24, 24], \"bins\": 8, "
    "\"overwrite\": true, \"report\": false}", argc > 2 ? argv[2] : "native",
    argc > 1 ? argv[1] : "consumer.raf");
  rc = raf_insitu_initialize(MPI_COMM_WORLD, config);
  if (rc)
  {
    fprintf(stderr, "consumer: %s\n", raf_insitu_last_error());
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  parts = empty ? size - 1 : size;
  part = none >= 0 && rank > none ? rank - 1 : rank;
  z0 = part * 12 / parts;
  z1 = (part + 1) * 12 / parts - 1;
  if (rank == none)
  {
    z0 = 0;
    z1 = -1;
  }
  v = malloc(sizeof(double) * 144 * (size_t)(z1 - z0 + 2));
  for (k = z0; k <= z1; ++k)
    for (j = 0; j < 12; ++j)
      for (i = 0; i < 12; ++i)
        v[i + 12 * (j + 12 * (k - z0))] = sin(0.5 * i) * cos(0.3 * j) + 0.1 * k;
  raf_insitu_block_init(&b);
  b.whole_extent[1] = b.whole_extent[3] = b.whole_extent[5] = 11;
  b.whole_extent[0] = b.whole_extent[2] = b.whole_extent[4] = 0;
  b.extent[0] = 0; b.extent[1] = 11; b.extent[2] = 0; b.extent[3] = 11;
  b.extent[4] = z0; b.extent[5] = z1;
  a.name = "v";
  a.type = RAF_INSITU_FLOAT64;
  a.components = 1;
  a.data = v;
  a.num_tuples = 144 * (int64_t)(z1 - z0 + 1);
  b.num_arrays = rank == none ? 0 : 1;
  b.arrays = rank == none ? NULL : &a;
  rc = raf_insitu_execute(0, 0.0, &b);
  if (rc)
    fprintf(stderr, "consumer: %s\n", raf_insitu_last_error());
  raf_insitu_finalize();
  free(v);
  MPI_Finalize();
  return rc ? 1 : 0;
}

/*
 * Gray-Scott reaction-diffusion in 3D, on MPI with a 3D block decomposition (MPI_Cart_create),
 * computing ray attenuation function stores in situ through the RAF C API.
 *
 *     u_t = Du lap(u) - u v^2 + F (1 - u)
 *     v_t = Dv lap(v) + u v^2 - (F + k) v
 *
 * explicit Euler, 7-point Laplacian on a unit grid, periodic boundaries. The initial state
 * (u = 1, v = 0, a perturbed cube in the middle) depends on the global point index only, so the
 * field is the same for every number of ranks (up to the order of floating-point sums, which the
 * stencil fixes: the result is bitwise independent of the decomposition).
 *
 *     mpiexec -np 8 gray_scott --size 64 --steps 100 --every 10 --config raf.json \
 *         [--raw DIR] [--no-raf] [--float] [--contiguous | --z-fastest] [--stale-ghosts]
 *         [--F 0.035 --k 0.060 --Du 0.16 --Dv 0.08 --dt 1]
 *
 * Every step calls raf_insitu_execute (the configuration renders every --every'th step: the
 * option sets RAF_CATALYST_FREQUENCY); with --raw the field v is also written with MPI-IO every
 * --every'th step, as DIR/v_STEP.raw (the whole grid, x fastest, float64 or float32 little
 * endian), the baseline the in-situ store is compared with ("I/O time"). The block handed to
 * the adaptor is the simulation's own memory, with its ghost layer, exchanged after each update
 * (ghosts_current: the adaptor reads it and exchanges no boundary layers of its own; with
 * --stale-ghosts the layer is exchanged before the update, as many codes do, and the adaptor
 * skips it and exchanges); with
 * --contiguous, v is first copied without ghosts (then the adaptor reads it without a copy,
 * its zero-copy case); with --z-fastest, v is handed over as a C code stores it, z fastest with
 * its ghost layer (memory_layout RAF_INSITU_Z_FASTEST: the same store). The times of the
 * simulation step and of the raw write are handed to the adaptor (raf_insitu_record), which
 * prints and stores the report (Table 1) at the end.
 */
#include "raf_insitu.h"

#include <mpi.h>

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct
{
  int n[3];          /* global points */
  int steps, every;
  const char* config;
  const char* raw;
  int raf, single, contiguous, zfastest, stale;
  double F, k, Du, Dv, dt;
} Options;

typedef struct
{
  MPI_Comm cart;
  int rank, size, dims[3], coords[3];
  int lo[3], n[3];   /* first global index and points of this rank per axis */
  int nbr[3][2];     /* neighbour ranks: -, + per axis */
  double *u, *v, *u2, *v2; /* (n + 2)^3 with one ghost layer */
  float* vf;         /* --float: v as float32 for the adaptor and the raw file */
  void* vc;          /* --contiguous: v without ghosts; --z-fastest: v with ghosts, z fastest */
  MPI_Datatype face[3];
} Sim;

static void usage(void)
{
  fprintf(stderr,
    "usage: gray_scott [--size N | --size X Y Z] [--steps S] [--every K] [--config FILE]\n"
    "                  [--raw DIR] [--no-raf] [--float] [--contiguous | --z-fastest]\n"
    "                  [--stale-ghosts]\n"
    "                  [--F f] [--k k] [--Du d] [--Dv d] [--dt t]\n");
}

static int parse(int argc, char** argv, Options* o)
{
  int i;
  o->n[0] = o->n[1] = o->n[2] = 64;
  o->steps = 100;
  o->every = 10;
  o->config = NULL;
  o->raw = NULL;
  o->raf = 1;
  o->single = 0;
  o->contiguous = 0;
  o->zfastest = 0;
  o->stale = 0;
  o->F = 0.035;
  o->k = 0.060;
  o->Du = 0.16;
  o->Dv = 0.08;
  o->dt = 1.0;
  for (i = 1; i < argc; ++i)
  {
    const char* a = argv[i];
    int more = i + 1 < argc;
    if (!strcmp(a, "--size") && more)
    {
      o->n[0] = o->n[1] = o->n[2] = atoi(argv[++i]);
      if (i + 2 < argc && argv[i + 1][0] != '-' && argv[i + 2][0] != '-')
      {
        o->n[1] = atoi(argv[++i]);
        o->n[2] = atoi(argv[++i]);
      }
    }
    else if (!strcmp(a, "--steps") && more)
      o->steps = atoi(argv[++i]);
    else if (!strcmp(a, "--every") && more)
      o->every = atoi(argv[++i]);
    else if (!strcmp(a, "--config") && more)
      o->config = argv[++i];
    else if (!strcmp(a, "--raw") && more)
      o->raw = argv[++i];
    else if (!strcmp(a, "--no-raf"))
      o->raf = 0;
    else if (!strcmp(a, "--float"))
      o->single = 1;
    else if (!strcmp(a, "--contiguous"))
      o->contiguous = 1;
    else if (!strcmp(a, "--z-fastest"))
      o->zfastest = 1;
    else if (!strcmp(a, "--stale-ghosts"))
      o->stale = 1;
    else if (!strcmp(a, "--F") && more)
      o->F = atof(argv[++i]);
    else if (!strcmp(a, "--k") && more)
      o->k = atof(argv[++i]);
    else if (!strcmp(a, "--Du") && more)
      o->Du = atof(argv[++i]);
    else if (!strcmp(a, "--Dv") && more)
      o->Dv = atof(argv[++i]);
    else if (!strcmp(a, "--dt") && more)
      o->dt = atof(argv[++i]);
    else
    {
      fprintf(stderr, "gray_scott: unknown or incomplete option %s\n", a);
      usage();
      return 0;
    }
  }
  if (o->n[0] < 4 || o->n[1] < 4 || o->n[2] < 4 || o->steps < 0 || o->every < 1)
  {
    fprintf(stderr, "gray_scott: --size needs >= 4 points per axis, --steps >= 0, --every >= 1\n");
    return 0;
  }
  if (o->contiguous && o->zfastest)
  {
    fprintf(stderr, "gray_scott: --contiguous and --z-fastest exclude each other\n");
    return 0;
  }
  return 1;
}

/* Index of local point (i, j, k), ghosts at -1 and n. */
#define IDX(s, i, j, k) \
  ((size_t)((i) + 1) + (size_t)((s)->n[0] + 2) * ((size_t)((j) + 1) + (size_t)((s)->n[1] + 2) * (size_t)((k) + 1)))

/* A reproducible pseudo-random number in [0, 1) of a global point. */
static double noise(int i, int j, int k)
{
  uint64_t h = (uint64_t)i * 0x9E3779B97F4A7C15ULL ^ (uint64_t)j * 0xC2B2AE3D27D4EB4FULL ^
    (uint64_t)k * 0x165667B19E3779F9ULL;
  h ^= h >> 33;
  h *= 0xFF51AFD7ED558CCDULL;
  h ^= h >> 33;
  h *= 0xC4CEB9FE1A85EC53ULL;
  h ^= h >> 33;
  return (double)(h >> 11) / 9007199254740992.0;
}

static void setup(Sim* s, const Options* o)
{
  int periods[3] = { 1, 1, 1 }, a, i, j, k;
  size_t total;
  MPI_Comm_size(MPI_COMM_WORLD, &s->size);
  s->dims[0] = s->dims[1] = s->dims[2] = 0;
  MPI_Dims_create(s->size, 3, s->dims);
  MPI_Cart_create(MPI_COMM_WORLD, 3, s->dims, periods, 0, &s->cart);
  MPI_Comm_rank(s->cart, &s->rank);
  MPI_Cart_coords(s->cart, s->rank, 3, s->coords);
  for (a = 0; a < 3; ++a)
  {
    int base = o->n[a] / s->dims[a], extra = o->n[a] % s->dims[a], c = s->coords[a];
    s->n[a] = base + (c < extra ? 1 : 0);
    s->lo[a] = c * base + (c < extra ? c : extra);
    MPI_Cart_shift(s->cart, a, 1, &s->nbr[a][0], &s->nbr[a][1]);
  }
  total = (size_t)(s->n[0] + 2) * (s->n[1] + 2) * (s->n[2] + 2);
  s->u = calloc(total, sizeof(double));
  s->v = calloc(total, sizeof(double));
  s->u2 = calloc(total, sizeof(double));
  s->v2 = calloc(total, sizeof(double));
  s->vf = o->single ? calloc(total, sizeof(float)) : NULL;
  s->vc = o->contiguous ? calloc((size_t)s->n[0] * s->n[1] * s->n[2], o->single ? 4 : 8)
    : o->zfastest        ? calloc(total, o->single ? 4 : 8)
                         : NULL;
  for (k = 0; k < s->n[2]; ++k)
    for (j = 0; j < s->n[1]; ++j)
      for (i = 0; i < s->n[0]; ++i)
      {
        int g[3] = { s->lo[0] + i, s->lo[1] + j, s->lo[2] + k }, inside = 1;
        double r = noise(g[0], g[1], g[2]);
        for (a = 0; a < 3; ++a)
        {
          int c = o->n[a] / 2, h = o->n[a] / 8 + 1;
          inside = inside && g[a] >= c - h && g[a] < c + h;
        }
        s->u[IDX(s, i, j, k)] = inside ? 0.5 + 0.05 * r : 1.0;
        s->v[IDX(s, i, j, k)] = inside ? 0.25 + 0.05 * r : 0.0;
      }
  /* Faces of the ghosted array: a plane of constant index along each axis, including the
   * ghost rows of the axes exchanged before it (x, then y, then z). */
  {
    int sizes[3] = { s->n[2] + 2, s->n[1] + 2, s->n[0] + 2 }; /* C order: z, y, x */
    for (a = 0; a < 3; ++a)
    {
      int sub[3] = { sizes[0], sizes[1], sizes[2] }, start[3] = { 0, 0, 0 };
      sub[2 - a] = 1;
      MPI_Type_create_subarray(3, sizes, sub, start, MPI_ORDER_C, MPI_DOUBLE, &s->face[a]);
      MPI_Type_commit(&s->face[a]);
    }
  }
}

/* Element offset of plane `p` (-1 .. n) of axis `a` in the ghosted array. */
static size_t plane(const Sim* s, int a, int p)
{
  int i[3] = { -1, -1, -1 };
  i[a] = p;
  return IDX(s, i[0], i[1], i[2]);
}

static void halo(Sim* s, double* f)
{
  int a;
  for (a = 0; a < 3; ++a)
  {
    /* send my last plane up, receive the lower ghost; then the other way */
    MPI_Sendrecv(f + plane(s, a, s->n[a] - 1), 1, s->face[a], s->nbr[a][1], 10 + a,
      f + plane(s, a, -1), 1, s->face[a], s->nbr[a][0], 10 + a, s->cart, MPI_STATUS_IGNORE);
    MPI_Sendrecv(f + plane(s, a, 0), 1, s->face[a], s->nbr[a][0], 20 + a,
      f + plane(s, a, s->n[a]), 1, s->face[a], s->nbr[a][1], 20 + a, s->cart, MPI_STATUS_IGNORE);
  }
}

/* One explicit Euler step. The ghost layers are exchanged once per step: after the update
 * (the default), so that they hold the current neighbours' values whenever the adaptor looks
 * (ghosts_current), or, with --stale-ghosts, before it (then the ghosts the adaptor sees are a
 * step old and it must not read them). The field is the same either way. */
static void step(Sim* s, const Options* o)
{
  const size_t sx = 1, sy = (size_t)(s->n[0] + 2), sz = sy * (size_t)(s->n[1] + 2);
  int i, j, k;
  double* t;
  if (o->stale)
  {
    halo(s, s->u);
    halo(s, s->v);
  }
  for (k = 0; k < s->n[2]; ++k)
    for (j = 0; j < s->n[1]; ++j)
      for (i = 0; i < s->n[0]; ++i)
      {
        const size_t c = IDX(s, i, j, k);
        const double u = s->u[c], v = s->v[c];
        const double lu = ((s->u[c - sx] + s->u[c + sx]) + (s->u[c - sy] + s->u[c + sy]) +
                            (s->u[c - sz] + s->u[c + sz])) - 6.0 * u;
        const double lv = ((s->v[c - sx] + s->v[c + sx]) + (s->v[c - sy] + s->v[c + sy]) +
                            (s->v[c - sz] + s->v[c + sz])) - 6.0 * v;
        const double uvv = u * v * v;
        s->u2[c] = u + o->dt * (o->Du * lu - uvv + o->F * (1.0 - u));
        s->v2[c] = v + o->dt * (o->Dv * lv + uvv - (o->F + o->k) * v);
      }
  t = s->u;
  s->u = s->u2;
  s->u2 = t;
  t = s->v;
  s->v = s->v2;
  s->v2 = t;
  if (!o->stale)
  {
    halo(s, s->u);
    halo(s, s->v);
  }
}

/* The field v over the whole grid with MPI-IO: each rank writes its own points. Returns bytes. */
static double write_raw(Sim* s, const Options* o, int stepno)
{
  char path[4096];
  int gsizes[3] = { o->n[2], o->n[1], o->n[0] };
  int lsizes[3] = { s->n[2], s->n[1], s->n[0] };
  int gstart[3] = { s->lo[2], s->lo[1], s->lo[0] };
  int msizes[3] = { s->n[2] + 2, s->n[1] + 2, s->n[0] + 2 };
  int mstart[3] = { 1, 1, 1 };
  MPI_Datatype etype = o->single ? MPI_FLOAT : MPI_DOUBLE, filetype, memtype;
  MPI_File fh;
  const void* data = o->single ? (const void*)s->vf : (const void*)s->v;
  int rc;
  snprintf(path, sizeof(path), "%s/v_%06d.raw", o->raw, stepno);
  MPI_Type_create_subarray(3, gsizes, lsizes, gstart, MPI_ORDER_C, etype, &filetype);
  MPI_Type_commit(&filetype);
  MPI_Type_create_subarray(3, msizes, lsizes, mstart, MPI_ORDER_C, etype, &memtype);
  MPI_Type_commit(&memtype);
  rc = MPI_File_open(s->cart, path, MPI_MODE_CREATE | MPI_MODE_WRONLY, MPI_INFO_NULL, &fh);
  if (rc != MPI_SUCCESS)
  {
    if (s->rank == 0)
      fprintf(stderr, "gray_scott: cannot open %s for writing\n", path);
    MPI_Abort(MPI_COMM_WORLD, 3);
  }
  MPI_File_set_size(fh, 0);
  MPI_File_set_view(fh, 0, etype, filetype, "native", MPI_INFO_NULL);
  MPI_File_write_all(fh, data, 1, memtype, MPI_STATUS_IGNORE);
  MPI_File_close(&fh);
  MPI_Type_free(&filetype);
  MPI_Type_free(&memtype);
  return (double)s->n[0] * s->n[1] * s->n[2] * (o->single ? 4.0 : 8.0);
}

static int check(int rc, const char* what, int rank)
{
  if (rc != RAF_INSITU_OK && rank == 0)
  {
    fprintf(stderr, "gray_scott: %s: %s (%s)\n", what, raf_insitu_last_error(),
      raf_insitu_status_name(rc));
  }
  return rc;
}

int main(int argc, char** argv)
{
  Options o;
  Sim s;
  raf_insitu_array arrays[2];
  raf_insitu_block block;
  double sim_total = 0.0, raw_total = 0.0, t0, t1;
  int n, a, raw_writes = 0, failures = 0, rc;
  char every[32];

  MPI_Init(&argc, &argv);
  if (!parse(argc, argv, &o))
  {
    MPI_Finalize();
    return 2;
  }
  memset(&s, 0, sizeof(s));
  setup(&s, &o);
  if (!o.stale)
  {
    /* the initial state's ghosts, so that every step finds them current */
    halo(&s, s.u);
    halo(&s, s.v);
  }

  if (o.raf)
  {
    /* --every is the output frequency: the configuration's "frequency", replaced. */
    snprintf(every, sizeof(every), "%d", o.every);
    setenv("RAF_CATALYST_FREQUENCY", every, 1);
    rc = raf_insitu_initialize(s.cart, o.config);
    if (check(rc, "raf_insitu_initialize", s.rank))
    {
      MPI_Finalize();
      return 1;
    }
  }

  /* The block: this rank's points (disjoint from the neighbours'), stored with one ghost layer. */
  raf_insitu_block_init(&block);
  for (a = 0; a < 3; ++a)
  {
    block.origin[a] = 0.0;
    block.spacing[a] = 1.0;
    block.extent[2 * a] = s.lo[a];
    block.extent[2 * a + 1] = s.lo[a] + s.n[a] - 1;
    block.whole_extent[2 * a] = 0;
    block.whole_extent[2 * a + 1] = o.n[a] - 1;
    block.ghost_layers[2 * a] = block.ghost_layers[2 * a + 1] = 1;
  }
  /* exchanged after each update: the adaptor reads them instead of exchanging its own layers */
  block.ghosts_current = o.stale ? 0 : 1;
  n = (s.n[0] + 2) * (s.n[1] + 2) * (s.n[2] + 2);
  if (o.contiguous)
  {
    /* v alone, without ghosts (u is not passed: the arrays of a block share its layout) */
    for (a = 0; a < 6; ++a)
      block.ghost_layers[a] = 0;
    n = s.n[0] * s.n[1] * s.n[2];
  }
  if (o.zfastest)
    block.memory_layout = RAF_INSITU_Z_FASTEST; /* v alone, as for --contiguous */
  arrays[0].name = "v";
  arrays[0].type = o.single ? RAF_INSITU_FLOAT32 : RAF_INSITU_FLOAT64;
  arrays[0].components = 1;
  arrays[0].num_tuples = n;
  arrays[1].name = "u";
  arrays[1].type = RAF_INSITU_FLOAT64;
  arrays[1].components = 1;
  arrays[1].num_tuples = n;
  block.num_arrays = o.contiguous || o.zfastest ? 1 : 2;
  block.arrays = arrays;

  if (s.rank == 0)
  {
    printf("gray_scott: %d x %d x %d points on %d rank(s) (%d x %d x %d blocks), %d steps, "
           "output every %d, %s\n",
      o.n[0], o.n[1], o.n[2], s.size, s.dims[0], s.dims[1], s.dims[2], o.steps, o.every,
      o.single ? "float32" : "float64");
    fflush(stdout);
  }
  for (int it = 1; it <= o.steps; ++it)
  {
    MPI_Barrier(s.cart);
    t0 = MPI_Wtime();
    step(&s, &o);
    if (o.single)
    {
      for (size_t q = 0; q < (size_t)n; ++q)
        s.vf[q] = (float)s.v[q];
    }
    t1 = MPI_Wtime();
    sim_total += t1 - t0;
    if (o.raf)
      raf_insitu_record("simulation_s", t1 - t0);
    if (o.raw && it % o.every == 0)
    {
      double bytes;
      MPI_Barrier(s.cart);
      t0 = MPI_Wtime();
      bytes = write_raw(&s, &o, it);
      t1 = MPI_Wtime();
      raw_total += t1 - t0;
      ++raw_writes;
      if (o.raf)
      {
        raf_insitu_record("raw_write_s", t1 - t0);
        raf_insitu_record("raw_bytes", bytes);
      }
    }
    if (o.raf)
    {
      arrays[0].data = o.single ? (const void*)s.vf : (const void*)s.v;
      arrays[1].data = s.u;
      if (o.contiguous && raf_insitu_is_triggered(it))
      {
        size_t q = 0;
        for (int k = 0; k < s.n[2]; ++k)
          for (int j = 0; j < s.n[1]; ++j)
            for (int i = 0; i < s.n[0]; ++i, ++q)
            {
              if (o.single)
                ((float*)s.vc)[q] = s.vf[IDX(&s, i, j, k)];
              else
                ((double*)s.vc)[q] = s.v[IDX(&s, i, j, k)];
            }
        arrays[0].data = s.vc;
      }
      if (o.zfastest && raf_insitu_is_triggered(it))
      {
        /* v[i][j][k] over the ghosted box: what a C code with z as its last index holds */
        const size_t mx = (size_t)s.n[0] + 2, my = (size_t)s.n[1] + 2, mz = (size_t)s.n[2] + 2;
        for (size_t i = 0; i < mx; ++i)
          for (size_t j = 0; j < my; ++j)
            for (size_t k = 0; k < mz; ++k)
            {
              const size_t from = i + mx * (j + my * k), to = k + mz * (j + my * i);
              if (o.single)
                ((float*)s.vc)[to] = s.vf[from];
              else
                ((double*)s.vc)[to] = s.v[from];
            }
        arrays[0].data = s.vc;
      }
      rc = raf_insitu_execute(it, it * o.dt, &block);
      if (check(rc, "raf_insitu_execute", s.rank))
        ++failures; /* the simulation goes on */
    }
  }
  if (s.rank == 0)
  {
    printf("gray_scott: simulation %.6f s per step", o.steps ? sim_total / o.steps : 0.0);
    if (raw_writes)
      printf(", raw write %.6f s per write", raw_total / raw_writes);
    printf("\n");
    fflush(stdout);
  }
  if (o.raf)
    check(raf_insitu_finalize(), "raf_insitu_finalize", s.rank);
  for (a = 0; a < 3; ++a)
    MPI_Type_free(&s.face[a]);
  MPI_Comm_free(&s.cart);
  free(s.u);
  free(s.v);
  free(s.u2);
  free(s.v2);
  free(s.vf);
  free(s.vc);
  MPI_Finalize();
  return failures ? 1 : 0;
}

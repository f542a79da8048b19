/* Counts and times the MPI calls of a run, per rank (benchmarks/bench_dense.py, the dense
   state on 2 ranks): preloaded into lmp (LD_PRELOAD), it wraps each call through MPICH's
   profiling interface (PMPI_*) and at MPI_Finalize writes "call count seconds" lines to
   $PYFIBERLMP_MPI_CALLS.<rank>.  Built by the benchmark with the environment's mpicc. */
#include <mpi.h>
#include <stdio.h>
#include <stdlib.h>

enum { ALLREDUCE, WAIT, WAITALL, SEND, RECV, SENDRECV, IRECV, ISEND, BARRIER, BCAST, ALLTOALL, NCALL };
static const char *call_name[NCALL] = {"Allreduce", "Wait", "Waitall", "Send", "Recv", "Sendrecv",
                                       "Irecv", "Isend", "Barrier", "Bcast", "Alltoall"};
static long calls[NCALL];
static double seconds[NCALL];

#define TIMED(k, expr)                          \
  do {                                          \
    const double t0 = PMPI_Wtime();             \
    const int rc = (expr);                      \
    seconds[k] += PMPI_Wtime() - t0;            \
    calls[k]++;                                 \
    return rc;                                  \
  } while (0)

int MPI_Allreduce(const void *s, void *r, int n, MPI_Datatype t, MPI_Op o, MPI_Comm c)
{ TIMED(ALLREDUCE, PMPI_Allreduce(s, r, n, t, o, c)); }
int MPI_Wait(MPI_Request *q, MPI_Status *st) { TIMED(WAIT, PMPI_Wait(q, st)); }
int MPI_Waitall(int n, MPI_Request *q, MPI_Status *st) { TIMED(WAITALL, PMPI_Waitall(n, q, st)); }
int MPI_Send(const void *b, int n, MPI_Datatype t, int d, int g, MPI_Comm c)
{ TIMED(SEND, PMPI_Send(b, n, t, d, g, c)); }
int MPI_Recv(void *b, int n, MPI_Datatype t, int s, int g, MPI_Comm c, MPI_Status *st)
{ TIMED(RECV, PMPI_Recv(b, n, t, s, g, c, st)); }
int MPI_Sendrecv(const void *sb, int sn, MPI_Datatype st, int d, int sg, void *rb, int rn, MPI_Datatype rt, int s,
                 int rg, MPI_Comm c, MPI_Status *status)
{ TIMED(SENDRECV, PMPI_Sendrecv(sb, sn, st, d, sg, rb, rn, rt, s, rg, c, status)); }
int MPI_Irecv(void *b, int n, MPI_Datatype t, int s, int g, MPI_Comm c, MPI_Request *q)
{ TIMED(IRECV, PMPI_Irecv(b, n, t, s, g, c, q)); }
int MPI_Isend(const void *b, int n, MPI_Datatype t, int d, int g, MPI_Comm c, MPI_Request *q)
{ TIMED(ISEND, PMPI_Isend(b, n, t, d, g, c, q)); }
int MPI_Barrier(MPI_Comm c) { TIMED(BARRIER, PMPI_Barrier(c)); }
int MPI_Bcast(void *b, int n, MPI_Datatype t, int root, MPI_Comm c) { TIMED(BCAST, PMPI_Bcast(b, n, t, root, c)); }
int MPI_Alltoall(const void *s, int sn, MPI_Datatype st, void *r, int rn, MPI_Datatype rt, MPI_Comm c)
{ TIMED(ALLTOALL, PMPI_Alltoall(s, sn, st, r, rn, rt, c)); }

int MPI_Finalize(void)
{
  const char *prefix = getenv("PYFIBERLMP_MPI_CALLS");
  int me;
  PMPI_Comm_rank(MPI_COMM_WORLD, &me);
  if (prefix) {
    char path[4096];
    snprintf(path, sizeof path, "%s.%d", prefix, me);
    FILE *out = fopen(path, "w");
    if (out) {
      for (int k = 0; k < NCALL; k++) fprintf(out, "%s %ld %.9g\n", call_name[k], calls[k], seconds[k]);
      fclose(out);
    }
  }
  return PMPI_Finalize();
}

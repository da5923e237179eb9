/* breakshot-study — grids and Monte-Carlo draws of shots, resumable, over threads, MPI ranks or
 * scheduler array shards (docs/study.md). The program is tools/study/cli.c; this is its entry. */
#include "study.h"

int main(int argc, char **argv) { return study_main(argc, argv); }

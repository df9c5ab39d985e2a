# Dask settings for the workers of a cluster of your own, as fefric's local cluster has
# them (fefric/sweeps/cluster.py, WORKER_SETTINGS; README, "Where it runs"):
#   DASK_CONFIG=examples/dask dask worker tcp://HOST:8786 --nworkers -1 --nthreads 1
distributed:
  nanny:
    pre-spawn-environ:
      # Dask's default 65536 fixes glibc's mmap threshold: 7x the page faults, a variant
      # 7 % slower (BENCHMARKS.md, the sweep section); null leaves it unset
      MALLOC_TRIM_THRESHOLD_: null
  admin:
    tick:
      interval: 500ms
    system-monitor:
      interval: 2s
  worker:
    profile:
      enabled: false

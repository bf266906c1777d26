# veritas-worker and the WorkerPool that supervises it (the server comes next).
include(worker.cmake)

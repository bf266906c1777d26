# veritas-server (CONTRACT §1): Beast listener, router, handlers, auth and limits, job dispatcher,
# stream hub; and veritas-worker, the process that runs one simulation at a time for it.
include(worker.cmake)  # veritas-worker and the WorkerPool that supervises it
include(server.cmake)  # veritas-server

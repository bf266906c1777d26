# veritas::storage — the Store interface (plain records) and its SQLite implementation.
include(sources.cmake)

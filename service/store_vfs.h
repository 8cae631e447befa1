// SQLite's shared memory (the -shm file of a WAL database) without dying of SIGBUS.
//
// SQLite maps the -shm file MAP_SHARED and writes into it on every transaction. When the file
// cannot take a write through the mapping (made immutable with chattr +i, its filesystem gone
// read-only or full), the kernel raises SIGBUS on the write, whose default action kills the
// server without a line in its log. The VFS here is SQLite's own "unix" VFS with one change:
// every shared-memory region it maps is registered with a SIGBUS handler, which replaces a
// faulting region by a private copy of its bytes (so the write that faulted, and SQLite's view
// of its wal-index, carry on unchanged in memory) and marks the failure. The store checks the
// mark after each call and refuses from then on (service/calibration_store.h): the process
// lives, logs why, and answers 503. A SIGBUS anywhere else goes to the handler before ours.
//
// Why not io/sigbus_guard.h: its pages are zero and read-only, for readers of a truncated
// file; SQLite writes into its mapping and needs the bytes it wrote. Why not
// locking_mode=EXCLUSIVE (which keeps the wal-index in the heap): it locks every other reader
// out of the file, the sqlite3 shell and backups included.
#ifndef IRONFIT_SERVICE_STORE_VFS_H_
#define IRONFIT_SERVICE_STORE_VFS_H_

namespace ironfit {

// The VFS's name for sqlite3_open_v2, registered (not as the default) on first use; nullptr
// when it cannot be registered (then SQLite's default is used, unguarded).
const char* GuardedVfsName();
// How many shared-memory regions faulted since the process started (0: none). A store notes
// the count at Open and compares.
int GuardedShmFaults();

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_STORE_VFS_H_

// SQLite's "unix" VFS with two changes: its shared memory (the -shm file of a WAL database)
// without dying of SIGBUS, and the WAL's writes of a commit passed on in one call.
//
// SIGBUS:
// SQLite maps the -shm file MAP_SHARED and writes into it on every transaction. When the file
// cannot take a write through the mapping (made immutable with chattr +i, its filesystem gone
// read-only or full), the kernel raises SIGBUS on the write, whose default action kills the
// server without a line in its log. Every shared-memory region the VFS maps is registered with a
// SIGBUS handler, which replaces a faulting region by a private copy of its bytes (so the write
// that faulted, and SQLite's view of its wal-index, carry on unchanged in memory) and marks the
// failure. The store checks the mark after each call and refuses from then on
// (service/calibration_store.h): the process lives, logs why, and answers 503. A SIGBUS anywhere
// else goes to the handler before ours.
//
// Why not io/sigbus_guard.h: its pages are zero and read-only, for readers of a truncated
// file; SQLite writes into its mapping and needs the bytes it wrote. Why not
// locking_mode=EXCLUSIVE (which keeps the wal-index in the heap): it locks every other reader
// out of the file, the sqlite3 shell and backups included.
//
// The WAL's writes: SQLite writes each frame of a commit in two calls (its 24-byte header, then
// the page): under load the service made 23 pwrite calls per request, 17 of them the WAL's (6 are
// the checkpoint's, into the database). With them joined: 2.7 % more requests/s. A WAL file's
// contiguous writes wait here, up to 64 KiB, and go out in one call:
//  - with a commit frame's page: a commit's frames are in the file when that write returns, before
//    SQLite makes them visible in the wal-index, and a failed write fails the commit;
//  - before the connection releases the WAL's write lock: frames of a transaction that spilled
//    its page cache and rolled back, written while no other writer can write, as SQLite writes
//    them (kept longer, they would land over the next writer's frames at the same offsets);
//  - before anything else is done with the WAL file: its sync, a read, its size, a truncation, a
//    file control, its close.
#ifndef IRONFIT_SERVICE_STORE_VFS_H_
#define IRONFIT_SERVICE_STORE_VFS_H_

#include <cstdint>

namespace ironfit {

// The VFS's name for sqlite3_open_v2, registered (not as the default) on first use; nullptr
// when it cannot be registered (then SQLite's default is used, unguarded).
const char* GuardedVfsName();
// How many shared-memory regions faulted since the process started (0: none). A store notes
// the count at Open and compares.
int GuardedShmFaults();
// How many writes the VFS has passed on to WAL files since the process started (for tests).
int64_t GuardedWalWrites();

}  // namespace ironfit

#endif  // IRONFIT_SERVICE_STORE_VFS_H_

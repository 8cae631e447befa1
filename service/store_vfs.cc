#include "service/store_vfs.h"

#include <signal.h>
#include <sqlite3.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <mutex>
#include <new>
#include <utility>

namespace ironfit {
namespace {

// Shared-memory regions are 32 KiB each, one per 4,096 WAL frames: 256 covers a WAL of a
// million frames (4 GB), far beyond the checkpoints' size. A region beyond the table is mapped
// unguarded, as SQLite alone would map it.
constexpr int kRegions = 256;

struct Region {
  std::atomic<uintptr_t> begin{0};
  std::atomic<std::size_t> length{0};
  std::atomic<const void*> owner{nullptr};  // The sqlite3_file that mapped it.
};
Region g_regions[kRegions];
std::atomic<int> g_faults{0};
struct sigaction g_previous = {};
sqlite3_vfs* g_real = nullptr;
sqlite3_vfs g_vfs = {};

// Async-signal-safe: atomics, memcpy, mmap and mremap only.
void OnSigbus(int signal_number, siginfo_t* info, void* context) {
  const uintptr_t address = reinterpret_cast<uintptr_t>(info->si_addr);
  for (Region& region : g_regions) {
    const uintptr_t begin = region.begin.load();
    const std::size_t length = region.length.load();
    if (begin == 0 || address < begin || address >= begin + length) continue;
    void* copy = mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (copy == MAP_FAILED) break;
    // Reading the file's pages still works; only writing through them faults.
    std::memcpy(copy, reinterpret_cast<void*>(begin), length);
    if (mremap(copy, length, length, MREMAP_MAYMOVE | MREMAP_FIXED,
               reinterpret_cast<void*>(begin)) == MAP_FAILED) {
      munmap(copy, length);
      break;
    }
    g_faults.fetch_add(1);
    return;  // The faulting write runs again, on the copy.
  }
  if (g_previous.sa_flags & SA_SIGINFO) {
    if (g_previous.sa_sigaction != nullptr) g_previous.sa_sigaction(signal_number, info, context);
    return;
  }
  if (g_previous.sa_handler == SIG_IGN) return;
  if (g_previous.sa_handler != SIG_DFL) return g_previous.sa_handler(signal_number);
  // The default: die of it, as without us (the fault happens again on return).
  signal(SIGBUS, SIG_DFL);
}

// A WAL file's writes not yet passed on: one contiguous range of the file (store_vfs.h says why).
// Below 128 KiB: the unix VFS writes at most 0x1ffff bytes a call and takes a larger count,
// masked, for a short write (SQLITE_FULL). 64 KiB holds 15 frames of 4 KiB pages.
struct PendingWrites {
  static constexpr int kCapacity = 64 * 1024;
  char bytes[kCapacity];
  int size = 0;
  sqlite3_int64 at = 0;           // Where bytes[0] goes.
  bool commit_page_next = false;  // The last write was a commit frame's header.
};

struct GuardedFile {
  sqlite3_file base;
  sqlite3_file* real;  // Follows this struct in the same allocation.
  // A WAL file: its writes in waiting (made at the first), and its database's file. A database
  // file: its WAL file while that is open, whose writes go out before the write lock is released.
  PendingWrites* pending;
  GuardedFile* partner;
};
GuardedFile* Guarded(sqlite3_file* file) { return reinterpret_cast<GuardedFile*>(file); }
sqlite3_file* Real(sqlite3_file* file) { return Guarded(file)->real; }

int ShmMap(sqlite3_file* file, int page, int page_bytes, int extend, void volatile** out) {
  const int rc = Real(file)->pMethods->xShmMap(Real(file), page, page_bytes, extend, out);
  if (rc != SQLITE_OK || *out == nullptr) return rc;
  const uintptr_t begin = reinterpret_cast<uintptr_t>(const_cast<void*>(*out));
  for (Region& region : g_regions) {
    if (region.begin.load() == begin) return rc;
  }
  for (Region& region : g_regions) {
    uintptr_t free = 0;
    if (region.begin.load() != 0) continue;
    region.length.store(static_cast<std::size_t>(page_bytes));
    region.owner.store(file);
    if (region.begin.compare_exchange_strong(free, begin)) break;
  }
  return rc;
}

int ShmUnmap(sqlite3_file* file, int delete_flag) {
  for (Region& region : g_regions) {
    if (region.owner.load() == file) {
      region.begin.store(0);
      region.owner.store(nullptr);
    }
  }
  return Real(file)->pMethods->xShmUnmap(Real(file), delete_flag);
}

std::atomic<int64_t> g_wal_writes{0};

// Passes a WAL file's waiting writes on; SQLITE_OK when there are none.
int Flush(GuardedFile* wal) {
  PendingWrites* pending = wal->pending;
  if (pending == nullptr || pending->size == 0) return SQLITE_OK;
  const int size = std::exchange(pending->size, 0);
  g_wal_writes.fetch_add(1, std::memory_order_relaxed);
  return wal->real->pMethods->xWrite(wal->real, pending->bytes, size, pending->at);
}

// The WAL's frame header is 24 bytes; bytes 4–7 hold the database's size in pages after a
// commit, and 0 in every other frame (sqlite.org/fileformat2.html, "WAL File Format").
constexpr int kFrameHeaderBytes = 24;
bool IsCommitFrameHeader(const void* data, int n) {
  if (n != kFrameHeaderBytes) return false;
  uint32_t pages_after_commit = 0;
  std::memcpy(&pages_after_commit, static_cast<const char*>(data) + 4, sizeof(pages_after_commit));
  return pages_after_commit != 0;
}

// A WAL write joins those waiting when it continues them; otherwise they go first. A commit's
// frames go out with its commit frame's page, in that write, so that its error fails the commit
// and the frames are in the file before SQLite makes them visible to other connections (in the
// wal-index, after this write returns; with synchronous=FULL after the sync as well).
int WalWrite(sqlite3_file* file, const void* data, int n, sqlite3_int64 at) {
  GuardedFile* wal = Guarded(file);
  if (wal->pending == nullptr) wal->pending = new (std::nothrow) PendingWrites;
  if (wal->pending == nullptr) {  // No memory for the buffer: written at once, as SQLite writes.
    g_wal_writes.fetch_add(1, std::memory_order_relaxed);
    return Real(file)->pMethods->xWrite(Real(file), data, n, at);
  }
  PendingWrites* pending = wal->pending;
  const bool ends_commit = std::exchange(pending->commit_page_next, false);
  const bool continues = at == pending->at + pending->size;
  if (pending->size > 0 && (!continues || n > PendingWrites::kCapacity - pending->size)) {
    const int rc = Flush(wal);
    if (rc != SQLITE_OK) return rc;
  }
  if (n >= PendingWrites::kCapacity) {
    g_wal_writes.fetch_add(1, std::memory_order_relaxed);
    return Real(file)->pMethods->xWrite(Real(file), data, n, at);
  }
  if (pending->size == 0) pending->at = at;
  std::memcpy(pending->bytes + pending->size, data, static_cast<std::size_t>(n));
  pending->size += n;
  pending->commit_page_next = IsCommitFrameHeader(data, n);
  return ends_commit ? Flush(wal) : SQLITE_OK;
}

// Every other call on a WAL file sees the file with its waiting writes in it.
#define IRONFIT_FLUSH_FIRST(name, method, signature, arguments)           \
  int name signature {                                                    \
    const int rc = Flush(Guarded(file));                                  \
    return rc != SQLITE_OK ? rc : Real(file)->pMethods->method arguments; \
  }
IRONFIT_FLUSH_FIRST(WalRead, xRead, (sqlite3_file * file, void* data, int n, sqlite3_int64 at),
                    (Real(file), data, n, at))
IRONFIT_FLUSH_FIRST(WalTruncate, xTruncate, (sqlite3_file * file, sqlite3_int64 size),
                    (Real(file), size))
IRONFIT_FLUSH_FIRST(WalFileSize, xFileSize, (sqlite3_file * file, sqlite3_int64* size),
                    (Real(file), size))
IRONFIT_FLUSH_FIRST(WalFileControl, xFileControl, (sqlite3_file * file, int op, void* arg),
                    (Real(file), op, arg))
IRONFIT_FLUSH_FIRST(WalSync, xSync, (sqlite3_file * file, int flags), (Real(file), flags))
#undef IRONFIT_FLUSH_FIRST

#define IRONFIT_FORWARD(name, signature, arguments) \
  int name signature { return Real(file)->pMethods->name arguments; }
IRONFIT_FORWARD(xRead, (sqlite3_file * file, void* data, int n, sqlite3_int64 at),
                (Real(file), data, n, at))
IRONFIT_FORWARD(xWrite, (sqlite3_file * file, const void* data, int n, sqlite3_int64 at),
                (Real(file), data, n, at))
IRONFIT_FORWARD(xTruncate, (sqlite3_file * file, sqlite3_int64 size), (Real(file), size))
IRONFIT_FORWARD(xSync, (sqlite3_file * file, int flags), (Real(file), flags))
IRONFIT_FORWARD(xFileSize, (sqlite3_file * file, sqlite3_int64* size), (Real(file), size))
IRONFIT_FORWARD(xLock, (sqlite3_file * file, int level), (Real(file), level))
IRONFIT_FORWARD(xUnlock, (sqlite3_file * file, int level), (Real(file), level))
IRONFIT_FORWARD(xCheckReservedLock, (sqlite3_file * file, int* out), (Real(file), out))
IRONFIT_FORWARD(xFileControl, (sqlite3_file * file, int op, void* arg), (Real(file), op, arg))
IRONFIT_FORWARD(xSectorSize, (sqlite3_file * file), (Real(file)))
IRONFIT_FORWARD(xDeviceCharacteristics, (sqlite3_file * file), (Real(file)))
IRONFIT_FORWARD(xFetch, (sqlite3_file * file, sqlite3_int64 at, int n, void** out),
                (Real(file), at, n, out))
IRONFIT_FORWARD(xUnfetch, (sqlite3_file * file, sqlite3_int64 at, void* p), (Real(file), at, p))
#undef IRONFIT_FORWARD

void ShmBarrier(sqlite3_file* file) { Real(file)->pMethods->xShmBarrier(Real(file)); }

// The WAL's write lock is the wal-index's lock 0 (WAL_WRITE_LOCK in SQLite's wal.c). What still
// waits when a connection releases it is a transaction's frames without their commit (a page
// cache spilled, then rolled back): they go out first, while no other writer can write, as SQLite
// wrote them. Kept any longer, they would land later over the frames of the next writer's
// commits at the same offsets (another connection's, another process's).
constexpr int kWalWriteLock = 0;
int ShmLock(sqlite3_file* file, int offset, int n, int flags) {
  GuardedFile* wal = Guarded(file)->partner;
  const bool releases_write_lock =
      (flags & SQLITE_SHM_UNLOCK) != 0 && offset <= kWalWriteLock && kWalWriteLock < offset + n;
  if (releases_write_lock && wal != nullptr) {
    // Not written, they were never part of a commit: nothing to report, and the lock must go.
    Flush(wal);
  }
  return Real(file)->pMethods->xShmLock(Real(file), offset, n, flags);
}

int Close(sqlite3_file* file) {
  GuardedFile* guarded = Guarded(file);
  if (guarded->partner != nullptr) guarded->partner->partner = nullptr;
  const int rc = guarded->real->pMethods->xClose(guarded->real);
  file->pMethods = nullptr;
  return rc;
}

int WalClose(sqlite3_file* file) {
  GuardedFile* wal = Guarded(file);
  const int flushed = Flush(wal);
  delete wal->pending;
  wal->pending = nullptr;
  const int rc = Close(file);
  return flushed != SQLITE_OK ? flushed : rc;
}

const sqlite3_io_methods kMethods = {3,
                                     &Close,
                                     &xRead,
                                     &xWrite,
                                     &xTruncate,
                                     &xSync,
                                     &xFileSize,
                                     &xLock,
                                     &xUnlock,
                                     &xCheckReservedLock,
                                     &xFileControl,
                                     &xSectorSize,
                                     &xDeviceCharacteristics,
                                     &ShmMap,
                                     &ShmLock,
                                     &ShmBarrier,
                                     &ShmUnmap,
                                     &xFetch,
                                     &xUnfetch};

const sqlite3_io_methods kWalMethods = {3,
                                        &WalClose,
                                        &WalRead,
                                        &WalWrite,
                                        &WalTruncate,
                                        &WalSync,
                                        &WalFileSize,
                                        &xLock,
                                        &xUnlock,
                                        &xCheckReservedLock,
                                        &WalFileControl,
                                        &xSectorSize,
                                        &xDeviceCharacteristics,
                                        &ShmMap,
                                        &ShmLock,
                                        &ShmBarrier,
                                        &ShmUnmap,
                                        &xFetch,
                                        &xUnfetch};

// A WAL file's database file, when both are ours (SQLite opens the database first).
GuardedFile* DatabaseOf(sqlite3_filename wal_name) {
  sqlite3_file* database = sqlite3_database_file_object(wal_name);
  if (database == nullptr || database->pMethods != &kMethods) return nullptr;
  return Guarded(database);
}

int Open(sqlite3_vfs*, sqlite3_filename name, sqlite3_file* file, int flags, int* out_flags) {
  GuardedFile* guarded = Guarded(file);
  guarded->base.pMethods = nullptr;
  guarded->real = reinterpret_cast<sqlite3_file*>(guarded + 1);
  guarded->pending = nullptr;
  guarded->partner = nullptr;
  const int rc = g_real->xOpen(g_real, name, guarded->real, flags, out_flags);
  // SQLite closes a file whose open failed only when pMethods is set.
  const sqlite3_io_methods* methods = guarded->real->pMethods;
  if (methods == nullptr) return rc == SQLITE_OK ? SQLITE_CANTOPEN : rc;
  // Only the unix VFS's version-3 files have the shared-memory and fetch methods we wrap.
  if (methods->iVersion < 3) {
    methods->xClose(guarded->real);
    return rc == SQLITE_OK ? SQLITE_CANTOPEN : rc;
  }
  const bool wal = (flags & SQLITE_OPEN_WAL) != 0 && name != nullptr;
  guarded->base.pMethods = wal ? &kWalMethods : &kMethods;
  if (wal) {
    guarded->partner = DatabaseOf(name);
    if (guarded->partner != nullptr) guarded->partner->partner = guarded;
  }
  return rc;
}

bool Register() {
  g_real = sqlite3_vfs_find("unix");
  if (g_real == nullptr) return false;
  g_vfs = *g_real;
  g_vfs.szOsFile = static_cast<int>(sizeof(GuardedFile)) + g_real->szOsFile;
  g_vfs.zName = "ironfit-guarded-shm";
  g_vfs.pNext = nullptr;
  g_vfs.xOpen = &Open;
  struct sigaction action = {};
  action.sa_sigaction = &OnSigbus;
  action.sa_flags = SA_SIGINFO;
  sigemptyset(&action.sa_mask);
  if (sigaction(SIGBUS, &action, &g_previous) != 0) return false;
  return sqlite3_vfs_register(&g_vfs, /*makeDflt=*/0) == SQLITE_OK;
}

}  // namespace

const char* GuardedVfsName() {
  static const bool registered = Register();
  return registered ? g_vfs.zName : nullptr;
}

int GuardedShmFaults() { return g_faults.load(); }

int64_t GuardedWalWrites() { return g_wal_writes.load(std::memory_order_relaxed); }

}  // namespace ironfit

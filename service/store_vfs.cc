#include "service/store_vfs.h"

#include <signal.h>
#include <sqlite3.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <cstring>
#include <mutex>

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

struct GuardedFile {
  sqlite3_file base;
  sqlite3_file* real;  // Follows this struct in the same allocation.
};
sqlite3_file* Real(sqlite3_file* file) { return reinterpret_cast<GuardedFile*>(file)->real; }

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
IRONFIT_FORWARD(xShmLock, (sqlite3_file * file, int offset, int n, int flags),
                (Real(file), offset, n, flags))
IRONFIT_FORWARD(xFetch, (sqlite3_file * file, sqlite3_int64 at, int n, void** out),
                (Real(file), at, n, out))
IRONFIT_FORWARD(xUnfetch, (sqlite3_file * file, sqlite3_int64 at, void* p), (Real(file), at, p))
#undef IRONFIT_FORWARD
void ShmBarrier(sqlite3_file* file) { Real(file)->pMethods->xShmBarrier(Real(file)); }
int Close(sqlite3_file* file) {
  const int rc = Real(file)->pMethods->xClose(Real(file));
  file->pMethods = nullptr;
  return rc;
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
                                     &xShmLock,
                                     &ShmBarrier,
                                     &ShmUnmap,
                                     &xFetch,
                                     &xUnfetch};

int Open(sqlite3_vfs*, sqlite3_filename name, sqlite3_file* file, int flags, int* out_flags) {
  GuardedFile* guarded = reinterpret_cast<GuardedFile*>(file);
  guarded->base.pMethods = nullptr;
  guarded->real = reinterpret_cast<sqlite3_file*>(guarded + 1);
  const int rc = g_real->xOpen(g_real, name, guarded->real, flags, out_flags);
  // SQLite closes a file whose open failed only when pMethods is set.
  const sqlite3_io_methods* methods = guarded->real->pMethods;
  if (methods != nullptr) {
    // Only the unix VFS's version-3 files have the shared-memory and fetch methods we wrap.
    guarded->base.pMethods = methods->iVersion >= 3 ? &kMethods : nullptr;
    if (guarded->base.pMethods == nullptr) methods->xClose(guarded->real);
  }
  return guarded->base.pMethods == nullptr && rc == SQLITE_OK ? SQLITE_CANTOPEN : rc;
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

}  // namespace ironfit

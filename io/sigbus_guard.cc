#include "io/sigbus_guard.h"

#include <signal.h>
#include <sys/mman.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <mutex>

namespace ironfit {
namespace {

enum SlotState : int { kFree = 0, kBusy = 1, kWatched = 2 };

// Lock-free so that the handler may read it; a slot's range is written while it is kBusy and
// published by the release store of kWatched.
struct Slot {
  std::atomic<int> state{kFree};
  std::atomic<std::uintptr_t> begin{0};
  std::atomic<std::uintptr_t> end{0};
  std::atomic<bool> hit{false};
};

Slot slots[kSigbusGuardSlots];
struct sigaction previous_action = {};
std::once_flag install_once;

// Maps zero pages over [faulting page, end) of the slot: the faulting read is retried on them.
bool ZeroRestOfSlot(Slot& slot, std::uintptr_t address) {
  const std::uintptr_t page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
  const std::uintptr_t from = address & ~(page - 1);
  const std::uintptr_t to = (slot.end.load(std::memory_order_acquire) + page - 1) & ~(page - 1);
  void* zeros = mmap(reinterpret_cast<void*>(from), to - from, PROT_READ,
                     MAP_PRIVATE | MAP_ANONYMOUS | MAP_FIXED, -1, 0);
  if (zeros == MAP_FAILED) return false;
  slot.hit.store(true, std::memory_order_release);
  return true;
}

void PassOn(int signal_number, siginfo_t* info, void* context) {
  if (previous_action.sa_flags & SA_SIGINFO) {
    previous_action.sa_sigaction(signal_number, info, context);
  } else if (previous_action.sa_handler != SIG_DFL && previous_action.sa_handler != SIG_IGN) {
    previous_action.sa_handler(signal_number);
  } else {
    // Restored, the fault repeats when this returns and takes the default action.
    sigaction(SIGBUS, &previous_action, nullptr);
  }
}

void OnSigbus(int signal_number, siginfo_t* info, void* context) {
  const std::uintptr_t address = reinterpret_cast<std::uintptr_t>(info->si_addr);
  for (Slot& slot : slots) {
    if (slot.state.load(std::memory_order_acquire) != kWatched) continue;
    if (address < slot.begin.load(std::memory_order_relaxed) ||
        address >= slot.end.load(std::memory_order_relaxed)) {
      continue;
    }
    if (ZeroRestOfSlot(slot, address)) return;
    break;
  }
  PassOn(signal_number, info, context);
}

void InstallHandler() {
  struct sigaction action = {};
  action.sa_sigaction = &OnSigbus;
  action.sa_flags = SA_SIGINFO | SA_ONSTACK;
  sigemptyset(&action.sa_mask);
  sigaction(SIGBUS, &action, &previous_action);
}

}  // namespace

int RegisterGuardedMapping(const void* begin, std::size_t length) {
  std::call_once(install_once, InstallHandler);
  for (int index = 0; index < kSigbusGuardSlots; ++index) {
    int expected = kFree;
    if (!slots[index].state.compare_exchange_strong(expected, kBusy)) continue;
    const std::uintptr_t from = reinterpret_cast<std::uintptr_t>(begin);
    slots[index].begin.store(from, std::memory_order_relaxed);
    slots[index].end.store(from + length, std::memory_order_relaxed);
    slots[index].hit.store(false, std::memory_order_relaxed);
    slots[index].state.store(kWatched, std::memory_order_release);
    return index;
  }
  return kNoSlot;
}

bool GuardedMappingWasHit(int slot) {
  return slot != kNoSlot && slots[slot].hit.load(std::memory_order_acquire);
}

void UnregisterGuardedMapping(int slot) {
  if (slot == kNoSlot) return;
  slots[slot].state.store(kFree, std::memory_order_release);
}

}  // namespace ironfit

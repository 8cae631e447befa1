// Reading a mapped file that another process truncates, without dying of SIGBUS.
//
// A page of a file mapping that lies past the file's end when it is touched raises SIGBUS (the
// default action kills the process with no message: exit 135). The guard's handler maps zero
// pages over the rest of a registered mapping, from the faulting page on, and marks it hit; the
// read that faulted then sees zeros and carries on, and the owner of the mapping, which checks
// Hit() once it is done with the bytes, refuses them with a message. A SIGBUS at any other
// address goes to the handler that was there before (glog's, a sanitizer's, or the default).
//
// Why by hand: neither the C++ library nor a Debian package offers this; it is the technique of
// databases that read through mappings. Async-signal-safety: the handler reads atomics and calls
// mmap and sigaction only (both system calls).
#ifndef IRONFIT_IO_SIGBUS_GUARD_H_
#define IRONFIT_IO_SIGBUS_GUARD_H_

#include <cstddef>

namespace ironfit {

// How many mappings the guard watches at once; Register beyond that returns kNoSlot.
inline constexpr int kSigbusGuardSlots = 64;
inline constexpr int kNoSlot = -1;

// Watches [begin, begin + length), a mapping made by the caller; installs the handler on first
// use. The slot to pass to the other calls, or kNoSlot when all slots are taken (the caller
// then reads the file another way).
int RegisterGuardedMapping(const void* begin, std::size_t length);
// Whether a read in the slot's mapping faulted past the file's end (its bytes from there on are
// zeros, not the file's).
bool GuardedMappingWasHit(int slot);
// Stops watching; call before unmapping.
void UnregisterGuardedMapping(int slot);

}  // namespace ironfit

#endif  // IRONFIT_IO_SIGBUS_GUARD_H_

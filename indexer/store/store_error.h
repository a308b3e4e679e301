#pragma once

#include <stdexcept>

namespace textile::store {

// Anything the store refuses: an unknown schema version, a locked or corrupt database, an I/O
// error. what() names the directory and the cause.
class StoreError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A write the store could not make: the disk is full, a file size limit, a read-only file system,
// an I/O error, or corruption found while writing. The store then refuses every later write of
// this process without calling RocksDB (after a failed WAL append RocksDB's writer is in an error
// state, and Debian's build asserts on the next append), so a batch job must stop; what was
// committed before stays readable, and a rerun after the fault is removed resumes.
class StoreWriteError : public StoreError {
 public:
  using StoreError::StoreError;
};

}  // namespace textile::store

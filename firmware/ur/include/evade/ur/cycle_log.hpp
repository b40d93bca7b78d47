// CycleLog: the per-cycle CSV of evade-ur, written by a thread of its own. The control loop only
// copies a fixed-size record into a single-producer single-consumer ring (no allocation, no
// system call); the writer thread formats and writes. A file write that blocks (page-cache
// writeback on a busy disk can take 100 ms) then delays the log, not the robot. A full ring drops
// records and counts them.
#pragma once

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>
#include <thread>

#include "evade/runtime/ur5e.hpp"

namespace evade {
namespace ur {

struct CycleRecord {
  int64_t step;
  int64_t episode;
  double controller_time;  // [s] the state package's timestamp
  float q[ur5e::kNumJoints];
  float qdot[ur5e::kNumJoints];
  float obstacle[3];
  float target[3];
  float clearance;
  int source;
  int reason;
  double obstacle_age_ms;
  uint32_t obstacle_seq;
  int packages;
  uint32_t latency_us;
  uint32_t compute_us;
};

class CycleLog {
 public:
  static constexpr size_t kCapacity = 8192;  // records (82 s at 100 Hz)

  ~CycleLog() { close(); }
  // Opens PATH.tmp and starts the writer; false if the file cannot be created.
  bool open(const std::string& path);
  bool is_open() const { return file_ != nullptr; }
  // Control loop side: copies the record into the ring (dropped if full).
  void push(const CycleRecord& r);
  // Stops the writer after it has written everything, closes and renames PATH.tmp to PATH.
  void close();
  uint64_t dropped() const { return dropped_.load(); }

 private:
  void writer();
  void write(const CycleRecord& r);

  std::string path_;
  FILE* file_ = nullptr;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<size_t> head_{0}, tail_{0};  // head: next to write (producer), tail: next to read
  std::atomic<uint64_t> dropped_{0};
  CycleRecord ring_[kCapacity];
};

}  // namespace ur
}  // namespace evade

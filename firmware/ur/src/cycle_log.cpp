#include "evade/ur/cycle_log.hpp"

#include <chrono>
#include <cstdio>

#include "evade/runtime/kinematics.hpp"

namespace evade {
namespace ur {

bool CycleLog::open(const std::string& path) {
  path_ = path;
  file_ = std::fopen((path + ".tmp").c_str(), "w");
  if (!file_) return false;
  // The columns of `evade eval --record` first, so the plot scripts read it.
  std::fprintf(file_,
               "step,t,ee_x,ee_y,ee_z,obstacle_x,obstacle_y,obstacle_z,target_x,target_y,"
               "target_z,clearance,episode,controller_time,q0,q1,q2,q3,q4,q5,qdot0,qdot1,qdot2,"
               "qdot3,qdot4,qdot5,source,reason,obstacle_age_ms,obstacle_seq,packages,latency_us,"
               "compute_us\n");
  stop_ = false;
  thread_ = std::thread([this] { writer(); });
  return true;
}

void CycleLog::push(const CycleRecord& r) {
  const size_t head = head_.load(std::memory_order_relaxed);
  if (head - tail_.load(std::memory_order_acquire) >= kCapacity) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  ring_[head % kCapacity] = r;
  head_.store(head + 1, std::memory_order_release);
}

void CycleLog::writer() {
  while (true) {
    const bool stopping = stop_.load(std::memory_order_acquire);
    const size_t head = head_.load(std::memory_order_acquire);
    size_t tail = tail_.load(std::memory_order_relaxed);
    for (; tail != head; ++tail) {
      write(ring_[tail % kCapacity]);
      tail_.store(tail + 1, std::memory_order_release);
    }
    if (stopping) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

void CycleLog::write(const CycleRecord& r) {
  double q[ur5e::kNumJoints];
  for (int j = 0; j < ur5e::kNumJoints; ++j) q[j] = r.q[j];
  FkResult<double> fk;
  forward_kinematics(q, &fk);
  const Vec3<double> ee = fk.frame[ur5e::kNumJoints].p;
  std::fprintf(file_,
               "%lld,%.3f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%lld,%.4f,"
               "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,%d,%.3f,%u,%d,%u,"
               "%u\n",
               static_cast<long long>(r.step), static_cast<double>(r.step) * 0.01, ee.x, ee.y, ee.z,
               r.obstacle[0], r.obstacle[1], r.obstacle[2], r.target[0], r.target[1], r.target[2],
               r.clearance, static_cast<long long>(r.episode), r.controller_time, r.q[0], r.q[1],
               r.q[2], r.q[3], r.q[4], r.q[5], r.qdot[0], r.qdot[1], r.qdot[2], r.qdot[3],
               r.qdot[4], r.qdot[5], r.source, r.reason, r.obstacle_age_ms, r.obstacle_seq,
               r.packages, r.latency_us, r.compute_us);
}

void CycleLog::close() {
  if (!file_) return;
  stop_.store(true, std::memory_order_release);
  if (thread_.joinable()) thread_.join();
  std::fclose(file_);
  file_ = nullptr;
  if (std::rename((path_ + ".tmp").c_str(), path_.c_str()) != 0)
    std::fprintf(stderr, "evade-ur: error: cannot rename '%s.tmp'\n", path_.c_str());
}

}  // namespace ur
}  // namespace evade

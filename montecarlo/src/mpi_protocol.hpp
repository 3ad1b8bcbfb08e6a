#pragma once
// The messages of an MPI campaign (mpi_campaign.hpp), all on MPI_COMM_WORLD, all as bytes, all
// from and to each rank's main thread. Per pair of ranks MPI delivers in send order, which the
// protocol relies on (a worker's results arrive before its kDone).
//
//   worker -> 0  kHello    u32 threads, then the fingerprint of campaign + inputs + build, or
//                          "!" + the error that stopped the worker from reading the campaign
//   0 -> worker  kStart    (empty) every rank agrees: ask for work (else kBye at once)
//   worker -> 0  kRequest  (empty) the worker has idle threads: it wants one block
//   0 -> worker  kBlock    u64 block id, u32 n, n x (i32 cell, u32 run); n = 0: no more blocks
//   worker -> 0  kResult   u64 block id, u32 index in block, then run_result_codec bytes
//   0 -> worker  kStop     (empty) stop: start no more runs, send what is finished, then kDone
//   worker -> 0  kDone     u8 1 if the worker stopped on its own signal
//   0 -> worker  kBye      (empty) the last message: the worker may finalize
#include <mpi.h>

#include <chrono>
#include <cstdint>
#include <cstring>
#include <deque>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>

namespace navmc::mc::mpi_detail {

enum Tag : int { kHello = 1, kStart, kRequest, kBlock, kResult, kStop, kDone, kBye };

inline void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

inline void send(int dest, Tag tag, std::string_view bytes) {
  check(MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD), "MPI_Send");
}

/// Sends in flight without blocking the caller: Open MPI spins in a blocking MPI_Send of a large
/// (rendezvous) message until the receiver takes it, which would steal the core from the rank's
/// compute threads while rank 0 is busy committing. Per destination, MPI matches them in order.
class SendQueue {
 public:
  ~SendQueue() { drain(); }
  void post(int dest, Tag tag, std::string bytes) {
    Pending& p = pending_.emplace_back();  // deque: the buffers never move while in flight
    p.bytes = std::move(bytes);
    check(MPI_Isend(p.bytes.data(), static_cast<int>(p.bytes.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD,
                    &p.request),
          "MPI_Isend");
  }
  /// Retire the sends that completed; true if none is left.
  bool progress() {
    while (!pending_.empty()) {
      int done = 0;
      check(MPI_Test(&pending_.front().request, &done, MPI_STATUS_IGNORE), "MPI_Test");
      if (!done) return false;
      pending_.pop_front();
    }
    return true;
  }
  /// Until every send completed (polling, so as not to spin).
  void drain() {
    while (!progress()) std::this_thread::sleep_for(std::chrono::microseconds(200));
  }

 private:
  struct Pending {
    std::string bytes;
    MPI_Request request = MPI_REQUEST_NULL;
  };
  std::deque<Pending> pending_;
};

struct Message {
  int source = -1;
  int tag = 0;
  std::string bytes;
};

/// The next message from `source` (MPI_ANY_SOURCE: anyone) if one has arrived.
inline bool poll(int source, Message& m) {
  int flag = 0;
  MPI_Status st;
  check(MPI_Iprobe(source, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
  if (!flag) return false;
  int n = 0;
  check(MPI_Get_count(&st, MPI_BYTE, &n), "MPI_Get_count");
  m.source = st.MPI_SOURCE;
  m.tag = st.MPI_TAG;
  m.bytes.resize(static_cast<std::size_t>(n));
  check(MPI_Recv(m.bytes.data(), n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Recv");
  return true;
}

/// Block until a message from `source` arrives.
inline Message receive(int source) {
  Message m;
  MPI_Status st;
  check(MPI_Probe(source, MPI_ANY_TAG, MPI_COMM_WORLD, &st), "MPI_Probe");
  int n = 0;
  check(MPI_Get_count(&st, MPI_BYTE, &n), "MPI_Get_count");
  m.source = st.MPI_SOURCE;
  m.tag = st.MPI_TAG;
  m.bytes.resize(static_cast<std::size_t>(n));
  check(MPI_Recv(m.bytes.data(), n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE),
        "MPI_Recv");
  return m;
}

template <class T>
void append(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

/// Reads fixed-size fields off the front of a message.
class Fields {
 public:
  explicit Fields(std::string_view b) : b_(b) {}
  template <class T>
  T get() {
    if (b_.size() < sizeof(T)) throw std::runtime_error("MPI campaign: truncated message");
    T v;
    std::memcpy(&v, b_.data(), sizeof(T));
    b_.remove_prefix(sizeof(T));
    return v;
  }
  std::string_view rest() const { return b_; }

 private:
  std::string_view b_;
};

}  // namespace navmc::mc::mpi_detail

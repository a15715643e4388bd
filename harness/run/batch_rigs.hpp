#pragma once
// The sockets a run (or a batch of runs) tests: which of the station's sockets have a unit, the
// unit's serial number, and its rig. On the in-process simulated station every socket has a world
// of its own (its unit, and a copy of the table commanded as the one table is); on hardware every
// socket has its own link and all share the one turntable (SharedTurntable). Everything is opened
// here, before anything is recorded or moves: a bad serial list or a link that cannot be opened is
// an error naming the socket.
#include <memory>
#include <string>
#include <vector>

#include "harness/run/run_job.hpp"
#include "harness/run/shared_turntable.hpp"
#include "harness/station/station.hpp"
#include "procedures/rig.hpp"

namespace hilt::run {

bool is_simulated(const station::Station& station);

// The station the request runs on: its file or the built-in simulated one, with --sim-units'
// sockets (A, B, ...) on the simulated one.
station::Station request_station(const RunRequest& request);

struct SocketRig {
  station::Socket socket;
  std::string serial;
  std::unique_ptr<procedures::Rig> rig;
};

struct BatchRigs {
  std::unique_ptr<SharedTurntable> table;  // a hardware batch's one table (declared first: the
                                           // rigs' handles go before it)
  std::vector<SocketRig> sockets;          // in socket order, the empty ones left out
};

// Throws hilt::InputError for a serial list that does not fit the station's sockets, and what the
// links throw when they cannot be opened (naming the socket when there are several).
BatchRigs make_rigs(const RunRequest& request, const station::Station& station);

}  // namespace hilt::run

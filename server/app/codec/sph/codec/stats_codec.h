// The statistics every frame, status reply and stats event carries: the core's StepStats plus
// the rates the server measures and the run state.
#pragma once

#include "flatbuffers/flatbuffers.h"
#include "sph/step_stats.h"
#include "sph/wire/common_generated.h"

namespace sph::codec {

struct RunStats {
  StepStats step;
  double steps_per_second = 0;  // measured over the last second of wall time
  double realtime_ratio = 0;    // simulated seconds per wall-clock second
  wire::RunState run_state = wire::RunState_Paused;
};

flatbuffers::Offset<wire::Stats> encode_stats(flatbuffers::FlatBufferBuilder& fbb,
                                              const RunStats& stats);

}  // namespace sph::codec

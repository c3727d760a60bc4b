// Parameters on the wire: the core's registry (ParamDecl, ParamValue) to and from the schema's
// tables. Type checks against the registry are the core's job (apply_param_updates); this layer
// only rejects values that are not even well formed.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "flatbuffers/flatbuffers.h"
#include "sph/params.h"
#include "sph/protocol/wire_error.h"
#include "sph/wire/common_generated.h"

namespace sph::codec {

using protocol::WireError;

using ParamValueOffsets = std::vector<flatbuffers::Offset<wire::ParamValue>>;

flatbuffers::Offset<wire::ParamValue> encode_param_value(flatbuffers::FlatBufferBuilder& fbb,
                                                         std::string_view name,
                                                         const ParamValue& value);
flatbuffers::Offset<wire::ParamDecl> encode_param_decl(flatbuffers::FlatBufferBuilder& fbb,
                                                       const ParamDecl& decl);

// Every registered parameter's current value, in registry order.
ParamValueOffsets encode_all_values(flatbuffers::FlatBufferBuilder& fbb, const Params& params);
std::vector<flatbuffers::Offset<wire::ParamDecl>> encode_all_decls(
    flatbuffers::FlatBufferBuilder& fbb);

// A wire value as the core's variant; MALFORMED when a required member is missing or the type
// is unknown to this build.
std::optional<WireError> decode_param_value(const wire::ParamValue& in, ParamUpdate& out);
std::optional<WireError> decode_param_values(
    const flatbuffers::Vector<flatbuffers::Offset<wire::ParamValue>>* in,
    std::vector<ParamUpdate>& out);

}  // namespace sph::codec

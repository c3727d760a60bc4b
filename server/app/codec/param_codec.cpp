#include "sph/codec/param_codec.h"

#include <variant>

namespace sph::codec {
namespace {

wire::ParamType to_wire(ParamType t) {
  switch (t) {
    case ParamType::kNumber:
      return wire::ParamType_Number;
    case ParamType::kVec3:
      return wire::ParamType_Vector3;
    case ParamType::kChoice:
      return wire::ParamType_Choice;
  }
  return wire::ParamType_Number;
}

wire::ParamMutability to_wire(ParamMutability m) {
  switch (m) {
    case ParamMutability::kLive:
      return wire::ParamMutability_Live;
    case ParamMutability::kNeedsReset:
      return wire::ParamMutability_NeedsReset;
    case ParamMutability::kReadOnly:
      return wire::ParamMutability_ReadOnly;
  }
  return wire::ParamMutability_ReadOnly;
}

WireError malformed(std::string message, std::string field = {}) {
  return {wire::ErrorCode_MALFORMED, std::move(message), std::move(field)};
}

}  // namespace

flatbuffers::Offset<wire::ParamValue> encode_param_value(flatbuffers::FlatBufferBuilder& fbb,
                                                         std::string_view name,
                                                         const ParamValue& value) {
  const auto name_off = fbb.CreateString(name);
  if (const auto* text = std::get_if<std::string>(&value)) {
    const auto text_off = fbb.CreateString(*text);
    return wire::CreateParamValue(fbb, name_off, wire::ParamType_Choice, 0.0, nullptr, text_off);
  }
  if (const auto* v = std::get_if<Vec3>(&value)) {
    const wire::Vec3d vec(v->x, v->y, v->z);
    return wire::CreateParamValue(fbb, name_off, wire::ParamType_Vector3, 0.0, &vec);
  }
  return wire::CreateParamValue(fbb, name_off, wire::ParamType_Number, std::get<double>(value));
}

flatbuffers::Offset<wire::ParamDecl> encode_param_decl(flatbuffers::FlatBufferBuilder& fbb,
                                                       const ParamDecl& d) {
  const auto name = fbb.CreateString(d.name);
  const auto unit = fbb.CreateString(d.unit);
  const auto description = fbb.CreateString(d.description);
  const auto def = encode_param_value(fbb, d.name, d.default_value);
  std::vector<flatbuffers::Offset<flatbuffers::String>> choices;
  for (std::string_view c : d.choices) choices.push_back(fbb.CreateString(c));
  const auto choices_off = fbb.CreateVector(choices);
  return wire::CreateParamDecl(fbb, name, unit, description, to_wire(d.type), d.min, d.max, def,
                               to_wire(d.mutability), choices_off);
}

ParamValueOffsets encode_all_values(flatbuffers::FlatBufferBuilder& fbb, const Params& params) {
  ParamValueOffsets out;
  for (const ParamDecl& d : param_decls()) {
    out.push_back(encode_param_value(fbb, d.name, get_param(params, d)));
  }
  return out;
}

std::vector<flatbuffers::Offset<wire::ParamDecl>> encode_all_decls(
    flatbuffers::FlatBufferBuilder& fbb) {
  std::vector<flatbuffers::Offset<wire::ParamDecl>> out;
  for (const ParamDecl& d : param_decls()) out.push_back(encode_param_decl(fbb, d));
  return out;
}

std::optional<WireError> decode_param_value(const wire::ParamValue& in, ParamUpdate& out) {
  if (!in.name() || in.name()->size() == 0) return malformed("parameter value without a name");
  out.name = in.name()->str();
  switch (in.type()) {
    case wire::ParamType_Number:
      out.value = in.number();
      return std::nullopt;
    case wire::ParamType_Vector3:
      if (!in.vector()) return malformed(out.name + ": Vector3 value without 'vector'", out.name);
      out.value = Vec3{in.vector()->x(), in.vector()->y(), in.vector()->z()};
      return std::nullopt;
    case wire::ParamType_Choice:
      if (!in.text()) return malformed(out.name + ": Choice value without 'text'", out.name);
      out.value = in.text()->str();
      return std::nullopt;
  }
  return malformed(out.name + ": unknown value type " + std::to_string(int(in.type())), out.name);
}

std::optional<WireError> decode_param_values(
    const flatbuffers::Vector<flatbuffers::Offset<wire::ParamValue>>* in,
    std::vector<ParamUpdate>& out) {
  out.clear();
  if (!in) return std::nullopt;
  for (const wire::ParamValue* v : *in) {
    if (!v) return malformed("null parameter value");
    ParamUpdate u;
    if (auto err = decode_param_value(*v, u)) return err;
    out.push_back(std::move(u));
  }
  return std::nullopt;
}

}  // namespace sph::codec

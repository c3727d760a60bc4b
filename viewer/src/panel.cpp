#include "panel.h"

#include <imgui.h>

#include <cmath>
#include <cstdio>

namespace sph::viewer {
namespace {

const char* connection_name(Connection c) {
  switch (c) {
    case Connection::kWaiting:
      return "waiting";
    case Connection::kConnected:
      return "connected";
    case Connection::kReconnecting:
      return "reconnecting";
  }
  return "?";
}

ImVec4 connection_color(Connection c) {
  switch (c) {
    case Connection::kConnected:
      return ImVec4(0.4f, 0.9f, 0.4f, 1.0f);
    case Connection::kReconnecting:
      return ImVec4(1.0f, 0.7f, 0.2f, 1.0f);
    default:
      return ImVec4(0.9f, 0.9f, 0.4f, 1.0f);
  }
}

void tooltip(const ParamDecl& d) {
  if (!ImGui::IsItemHovered()) return;
  ImGui::BeginTooltip();
  ImGui::PushTextWrapPos(360.0f);
  ImGui::TextUnformatted(d.description.c_str());
  if (d.type != ParamType::kChoice) ImGui::Text("range [%g, %g] %s", d.min, d.max, d.unit.c_str());
  ImGui::Text("default %s%s", format_value(d.default_value).c_str(),
              d.mutability == Mutability::kNeedsReset ? "  (changing it resets the scene)"
              : d.mutability == Mutability::kReadOnly ? "  (read-only)"
                                                      : "");
  ImGui::PopTextWrapPos();
  ImGui::EndTooltip();
}

bool finite_range(const ParamDecl& d) {
  return std::isfinite(d.min) && std::isfinite(d.max) && d.max > d.min;
}

}  // namespace

bool Panel::edit_param(const ParamDecl& d, ParamValue* v) {
  const std::string id = "##" + d.name;
  ImGui::SetNextItemWidth(-FLT_MIN);
  switch (d.type) {
    case ParamType::kNumber:
      // a slider where the range is finite and not huge, a field otherwise
      if (finite_range(d) && d.max - d.min <= 1e6) {
        const bool log = d.min > 0.0 && d.max / d.min >= 100.0;
        return ImGui::SliderScalar(id.c_str(), ImGuiDataType_Double, &v->number, &d.min, &d.max,
                                   "%.4g", log ? ImGuiSliderFlags_Logarithmic : 0);
      }
      return ImGui::InputDouble(id.c_str(), &v->number, 0.0, 0.0, "%.6g");
    case ParamType::kVector3: {
      const double speed = finite_range(d) ? (d.max - d.min) / 500.0 : 0.01;
      return ImGui::DragScalarN(id.c_str(), ImGuiDataType_Double, v->vector.data(), 3,
                                static_cast<float>(speed), finite_range(d) ? &d.min : nullptr,
                                finite_range(d) ? &d.max : nullptr, "%.3g");
    }
    case ParamType::kChoice: {
      bool changed = false;
      if (ImGui::BeginCombo(id.c_str(), v->text.c_str())) {
        for (const std::string& c : d.choices)
          if (ImGui::Selectable(c.c_str(), c == v->text)) {
            v->text = c;
            changed = true;
          }
        ImGui::EndCombo();
      }
      return changed;
    }
  }
  return false;
}

void Panel::draw_params(Session& s, PanelOutput* out) {
  if (s.decls.empty()) {
    ImGui::TextDisabled("(no parameter list yet)");
    return;
  }
  if (!ImGui::BeginTable("params", 2, ImGuiTableFlags_SizingStretchProp)) return;
  ImGui::TableSetupColumn("name", ImGuiTableColumnFlags_WidthFixed, 130.0f);
  ImGui::TableSetupColumn("value", ImGuiTableColumnFlags_WidthStretch);
  for (const ParamDecl& d : s.decls) {
    ImGui::TableNextRow();
    ImGui::TableNextColumn();
    ImGui::AlignTextToFramePadding();
    if (d.unit.empty() || d.unit == "-")
      ImGui::TextUnformatted(d.name.c_str());
    else
      ImGui::Text("%s [%s]", d.name.c_str(), d.unit.c_str());
    tooltip(d);
    ImGui::TableNextColumn();

    const ParamValue* current = s.value(d.name);
    ParamValue fallback = d.default_value;
    fallback.name = d.name;
    auto it = editing_.find(d.name);
    ParamValue v = it != editing_.end() ? it->second : current ? *current : fallback;
    v.name = d.name;
    v.type = d.type;

    if (d.mutability == Mutability::kReadOnly) {
      ImGui::TextDisabled("%s", format_value(v).c_str());
    } else {
      if (edit_param(d, &v)) editing_[d.name] = v;
      tooltip(d);
      // send once the edit is finished (slider released, field left, choice picked)
      const bool done =
          d.type == ParamType::kChoice ? editing_.count(d.name) > 0 : ImGui::IsItemDeactivated();
      if (done) {
        if (editing_.count(d.name)) {
          Request r;
          r.kind = RequestKind::kSetParams;
          r.values.push_back(editing_[d.name]);
          out->requests.push_back(std::move(r));
          s.param_errors.erase(d.name);
        }
        editing_.erase(d.name);
      }
    }
    if (auto e = s.param_errors.find(d.name); e != s.param_errors.end()) {
      ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
      ImGui::PushTextWrapPos(0.0f);
      ImGui::Text("%s: %s", e->second.code_name.c_str(), e->second.message.c_str());
      ImGui::PopTextWrapPos();
      ImGui::PopStyleColor();
    }
  }
  ImGui::EndTable();
}

PanelOutput Panel::draw(Session& s) {
  PanelOutput out;
  if (!s.show_panel) return out;
  ImGui::SetNextWindowPos(ImVec2(10, 10), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(390, 560), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowBgAlpha(0.85f);
  if (!ImGui::Begin("sph-viewer (H hides)", &s.show_panel)) {
    ImGui::End();
    return out;
  }
  // a panel along the left edge: the scene is drawn in the space right of it
  const ImVec2 pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
  if (pos.x < 0.25f * ImGui::GetIO().DisplaySize.x) out.covered_left_px = pos.x + size.x;

  // connection
  ImGui::TextColored(connection_color(s.connection), "%s", connection_name(s.connection));
  ImGui::SameLine();
  ImGui::TextDisabled("%s", s.endpoints.frames.c_str());
  if (s.hello_ok)
    ImGui::TextDisabled("%s, protocol %u.%u", s.server_name.c_str(), s.server_major,
                        s.server_minor);

  // server stats
  if (ImGui::CollapsingHeader("Stats", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::Text("scene %s   %s", s.scene.c_str(), std::string(run_state_name(s.run_state)).c_str());
    ImGui::Text("step %llu   t = %.3f s   %u particles", static_cast<unsigned long long>(s.step),
                s.sim_time, s.particles);
    ImGui::Text("%.0f steps/s   %.2f ms/step   x%.2f realtime", s.stats.steps_per_second,
                s.stats.step_ms, s.stats.realtime_ratio);
    ImGui::Text("density error avg %.2f%%  max %.2f%%", 100.0f * s.stats.avg_density_error,
                100.0f * s.stats.max_density_error);
    ImGui::Text("viewer %.0f fps   latency %.1f ms", s.fps, s.latency_ms);
    ImGui::Text("frames %llu   dropped %llu   rejected %llu",
                static_cast<unsigned long long>(s.counters.frames_received),
                static_cast<unsigned long long>(s.dropped_frames),
                static_cast<unsigned long long>(s.counters.frames_rejected));
  }

  // run controls
  auto simple = [&](RequestKind kind) {
    Request r;
    r.kind = kind;
    out.requests.push_back(std::move(r));
  };
  if (ImGui::Button(s.run_state == RunState::kPaused ? "Resume (Space)" : "Pause (Space)"))
    simple(s.run_state == RunState::kPaused ? RequestKind::kResume : RequestKind::kPause);
  ImGui::SameLine();
  if (ImGui::Button("Step (S)")) simple(RequestKind::kStep);
  ImGui::SameLine();
  if (ImGui::Button("Reset (R)")) simple(RequestKind::kReset);
  ImGui::SameLine();
  if (ImGui::Button("Camera (F)")) out.reset_camera = true;

  // scene and colour field
  if (!s.scenes.empty()) {
    for (size_t i = 0; i < s.scenes.size(); ++i)
      if (s.scenes[i] == s.scene) scene_index_ = static_cast<int>(i);
    ImGui::SetNextItemWidth(200);
    if (ImGui::BeginCombo("scene", s.scene.c_str())) {
      for (size_t i = 0; i < s.scenes.size(); ++i)
        if (ImGui::Selectable(s.scenes[i].c_str(), static_cast<int>(i) == scene_index_)) {
          Request r;
          r.kind = RequestKind::kLoadScene;
          r.scene = s.scenes[i];
          out.requests.push_back(std::move(r));
        }
      ImGui::EndCombo();
    }
  }
  ImGui::SetNextItemWidth(200);
  const std::string field(color_field_name(s.color_field));
  if (ImGui::BeginCombo("colour (C)", field.c_str())) {
    for (int f = 0; f < kColorFieldCount; ++f)
      if (ImGui::Selectable(std::string(color_field_name(f)).c_str(), f == s.color_field)) {
        Request r;
        r.kind = RequestKind::kSetColorField;
        r.color_field = f;
        out.requests.push_back(std::move(r));
      }
    ImGui::EndCombo();
  }
  ImGui::Checkbox("floor grid", &s.show_floor);

  if (ImGui::CollapsingHeader("Parameters", ImGuiTreeNodeFlags_DefaultOpen)) draw_params(s, &out);

  if (!s.last_error.empty())
    ImGui::TextColored(ImVec4(1.0f, 0.45f, 0.4f, 1.0f), "%s", s.last_error.c_str());
  if (!s.log.empty() && ImGui::CollapsingHeader("Events")) {
    for (const std::string& line : s.log) ImGui::TextWrapped("%s", line.c_str());
  }
  ImGui::End();
  return out;
}

void draw_connection_notice(const Session& s) {
  if (s.connection == Connection::kConnected && s.have_frame) return;
  const ImGuiViewport* vp = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(
      ImVec2(vp->WorkPos.x + 0.5f * vp->WorkSize.x, vp->WorkPos.y + 0.5f * vp->WorkSize.y),
      ImGuiCond_Always, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowBgAlpha(0.75f);
  const ImGuiWindowFlags flags = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize |
                                 ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoNav |
                                 ImGuiWindowFlags_NoInputs;
  if (ImGui::Begin("##notice", nullptr, flags)) {
    const int dots = static_cast<int>(ImGui::GetTime() * 2.0) % 4;
    const char* what =
        s.connection == Connection::kReconnecting ? "Reconnecting to" : "Waiting for";
    ImGui::Text("%s %s%.*s", what, s.endpoints.frames.c_str(), dots, "...");
    ImGui::TextDisabled("control %s", s.endpoints.control.c_str());
    ImGui::TextDisabled("start sph-server, or pass --server HOST / --frames EP");
  }
  ImGui::End();
}

}  // namespace sph::viewer

#include "view/event_script.h"

#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include "core/error.h"
#include "io/read_file.h"

namespace bc {
namespace {

std::vector<std::string> words_of(const std::string& line)
{
  std::istringstream in(line);
  std::vector<std::string> words;
  for (std::string w; in >> w;) words.push_back(w);
  return words;
}

double number_at(const std::vector<std::string>& w, size_t i, const std::string& where)
{
  if (i >= w.size()) fail(where, ": missing a number after '", w[i - 1], "'");
  char* end = nullptr;
  double x = std::strtod(w[i].c_str(), &end);
  if (w[i].empty() || *end || !std::isfinite(x)) fail(where, ": '", w[i], "' is not a number");
  return x;
}

}  // namespace

std::string canonical_key_name(const std::string& word)
{
  if (word.size() == 1) {
    unsigned char c = static_cast<unsigned char>(word[0]);
    if (std::isalpha(c)) return std::string(1, static_cast<char>(std::toupper(c)));
    if (std::isdigit(c)) return word;
    if (c == '-') return "minus";
    if (c == '=' || c == '+') return "equal";
  }
  std::string lower;
  for (char c : word) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (const char* name : {"minus", "equal", "escape", "backspace", "home", "space"})
    if (lower == name) return name;
  if (lower == "plus") return "equal";
  if (lower == "esc") return "escape";
  return "";
}

std::vector<ScriptedEvent> parse_event_script(const std::string& text, const std::string& source)
{
  std::vector<ScriptedEvent> events;
  std::string normalised = text;
  for (char& c : normalised)
    if (c == ';') c = '\n';
  std::istringstream lines(normalised);
  int number = 0;
  for (std::string line; std::getline(lines, line);) {
    ++number;
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::vector<std::string> w = words_of(line);
    if (w.empty()) continue;
    std::string where = source + ": event " + std::to_string(number) + " ('" + line + "')";
    if (w[0] != "frame" || w.size() < 3) fail(where, ": expected 'frame N drag|key|scroll|wait ...'");
    ScriptedEvent e;
    e.line = number;
    double frame = number_at(w, 1, where);
    if (frame < 0 || frame != static_cast<int>(frame) || frame > 1e9) fail(where, ": frame '", w[1], "' is not a frame number >= 0");
    e.frame = static_cast<int>(frame);
    const std::string& verb = w[2];
    size_t expected = 0;
    if (verb == "drag") {
      e.kind = ScriptedEvent::Kind::Drag;
      if (w.size() < 4) fail(where, ": drag needs a button (left, right, middle) and X0 Y0 X1 Y1");
      if (w[3] == "left") e.button = MouseButton::Left;
      else if (w[3] == "right") e.button = MouseButton::Right;
      else if (w[3] == "middle") e.button = MouseButton::Middle;
      else fail(where, ": unknown mouse button '", w[3], "' (left, right, middle)");
      e.x0 = number_at(w, 4, where);
      e.y0 = number_at(w, 5, where);
      e.x1 = number_at(w, 6, where);
      e.y1 = number_at(w, 7, where);
      expected = 8;
    } else if (verb == "key") {
      e.kind = ScriptedEvent::Kind::Key;
      if (w.size() < 4) fail(where, ": key needs a key name");
      std::string k = w[3];
      if (k.size() > 6 && (k.compare(0, 6, "shift+") == 0 || k.compare(0, 6, "Shift+") == 0)) {
        e.key.shift = true;
        k = k.substr(6);
      }
      e.key.name = canonical_key_name(k);
      if (e.key.name.empty())
        fail(where, ": unknown key '", k, "' (A..Z, 0..9, minus, equal, escape, backspace, home, space)");
      expected = 4;
    } else if (verb == "scroll") {
      e.kind = ScriptedEvent::Kind::Scroll;
      e.steps = number_at(w, 3, where);
      expected = 4;
    } else if (verb == "wait") {
      e.kind = ScriptedEvent::Kind::Wait;
      if (w.size() < 4) fail(where, ": wait needs a path");
      e.path = w[3];
      expected = 4;
    } else {
      fail(where, ": unknown event '", verb, "' (drag, key, scroll, wait)");
    }
    if (w.size() > expected) fail(where, ": unexpected '", w[expected], "' at the end");
    events.push_back(e);
  }
  return events;
}

std::string event_script_text(const std::string& file_or_text)
{
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file_or_text, ec)) return file_or_text;
  return read_file(file_or_text, "event script");
}

void apply_event(const ScriptedEvent& e, ViewController& c)
{
  switch (e.kind) {
    case ScriptedEvent::Kind::Drag:
      c.mouse_button(e.button, true, e.x0, e.y0);
      c.cursor_moved(e.x1, e.y1);
      c.mouse_button(e.button, false, e.x1, e.y1);
      break;
    case ScriptedEvent::Kind::Key: c.key(e.key); break;
    case ScriptedEvent::Kind::Scroll: c.scroll(e.steps); break;
    case ScriptedEvent::Kind::Wait: break;
  }
}

}  // namespace bc

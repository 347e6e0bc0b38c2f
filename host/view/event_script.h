#pragma once
// Scripted input for `blobcast view --events`: tests and demos drive the window through the
// same handlers as the mouse and keyboard. One event per line (or separated by ';'), '#'
// starts a comment:
//   frame N drag left|right|middle X0 Y0 X1 Y1   press at (X0, Y0), move to (X1, Y1), release
//   frame N key [shift+]KEY                     KEY: A..Z, 0..9, minus, equal, escape,
//                                               backspace, home, space
//   frame N scroll STEPS                        wheel steps, + zooms in
//   frame N wait PATH                           hold the script (and the window) until PATH
//                                               exists, at most 60 s: a step of an outside
//                                               program (a test editing the scene) comes first
// Events run at the start of frame N (0 = the first frame), in the order written.
#include <string>
#include <vector>

#include "view/view_controller.h"

namespace bc {

struct ScriptedEvent {
  enum class Kind { Drag, Key, Scroll, Wait };
  int frame = 0;
  Kind kind = Kind::Key;
  int line = 0;  // in the script, for messages
  MouseButton button = MouseButton::Left;
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  KeyPress key;
  double steps = 0;
  std::string path;
};

// Parses a script; fails naming `source`, the line and the offending word.
std::vector<ScriptedEvent> parse_event_script(const std::string& text, const std::string& source);

// --events FILE_OR_STRING: the file's text when the argument names an existing file, else the
// argument itself.
std::string event_script_text(const std::string& file_or_text);

// The key names a script may use (the bindings' names); "" when `word` is none.
std::string canonical_key_name(const std::string& word);

// Runs one event through the controller's handlers (Wait is the caller's: it needs a clock).
void apply_event(const ScriptedEvent& event, ViewController& controller);

}  // namespace bc

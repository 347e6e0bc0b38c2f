#pragma once
// The scene's inline "nodes" array, read straight from the scene text (docs/scene-format.md).
// A large scene is almost all nodes, and a JSON DOM of them was slow (10^6 nodes: 2.5 s with
// nlohmann::json), so parse_scene (scene.cpp) hands nlohmann the text with the array replaced
// by [] and takes the nodes from parse_node_array: the one parser of a node.
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "scene/scene.h"

namespace bc {

// Deeper nesting is refused (nlohmann's parser recurses).
inline constexpr int kMaxJsonDepth = 64;

// The value of the top-level key "nodes" when it is an array: from its '[' to just past its
// ']'. Of duplicate keys the last counts, as in the DOM.
struct NodeArraySpan {
  size_t begin = 0, end = 0;
};

// One pass over the whole text: fails with "SOURCE:LINE: JSON nested deeper than 64 levels"
// at the first bracket too deep, and finds the "nodes" array. On malformed JSON the span may
// be wrong or missing; the parse of the rest of the text reports such errors first.
std::optional<NodeArraySpan> scan_scene_text(std::string_view text, const std::string& source);

struct NodeArray {
  // A byte of the array that is not valid JSON, and why.
  struct SyntaxError {
    size_t offset;
    std::string cause;  // names the node, e.g. "nodes[3][1]: invalid literal ..."
  };
  // The first element that is not a node: nodes[index] (value -1) or nodes[index][value].
  struct NodeError {
    size_t index;
    int value;
    std::string cause;
  };
  std::vector<SceneNode> nodes;  // complete only without errors and with count <= kMaxNodes
  size_t count = 0;              // the array's elements
  std::optional<NodeError> node_error;
  std::optional<SyntaxError> syntax_error;  // count and node_error then stop there
};

// Parses the array at `span` of `text`: every element must be [x, y, z, R] or [x, y, z, R, s]
// of numbers. The JSON grammar is checked in full (strings, escapes, UTF-8, literals, nested
// values), numbers convert exactly as nlohmann::json's (correctly rounded; an integer 0 is +0;
// a number beyond a double is an error).
NodeArray parse_node_array(std::string_view text, NodeArraySpan span);

}  // namespace bc

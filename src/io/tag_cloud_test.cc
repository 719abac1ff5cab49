#include "io/tag_cloud.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/error.h"
#include "testing/temp_folder.h"

namespace bodies {
namespace {

using Weights = std::vector<std::pair<std::string, double>>;

int Count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// A small XML well-formedness check: the declaration, then properly nested elements with quoted
// attributes, and every '&' in text or attributes a predefined entity or &#39;. Returns
// "" when well-formed, else what is wrong.
std::string XmlProblem(const std::string& xml) {
  const std::string declaration = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>";
  if (xml.rfind(declaration, 0) != 0) return "no XML declaration";
  auto entity_ok = [&](std::size_t at) {
    for (const char* e : {"&amp;", "&lt;", "&gt;", "&quot;", "&#39;"}) {
      if (xml.compare(at, std::string(e).size(), e) == 0) return true;
    }
    return false;
  };
  std::vector<std::string> open;
  bool root_seen = false;
  for (std::size_t i = declaration.size(); i < xml.size(); ++i) {
    const char c = xml[i];
    if (c == '&' && !entity_ok(i)) return "bare & at " + std::to_string(i);
    if (c == '>') return "bare > at " + std::to_string(i);
    if (c != '<') continue;
    const bool closing = i + 1 < xml.size() && xml[i + 1] == '/';
    std::size_t j = i + (closing ? 2 : 1);
    std::string name;
    while (j < xml.size() && (std::isalnum(static_cast<unsigned char>(xml[j])) || xml[j] == '-')) {
      name += xml[j++];
    }
    if (name.empty()) return "empty tag name at " + std::to_string(i);
    char quote = 0;
    for (; j < xml.size() && (quote != 0 || xml[j] != '>'); ++j) {
      if (quote == 0 && (xml[j] == '"' || xml[j] == '\'')) {
        quote = xml[j];
      } else if (quote != 0 && xml[j] == quote) {
        quote = 0;
      } else if (xml[j] == '<') {
        return "< inside a tag at " + std::to_string(j);
      } else if (xml[j] == '&' && !entity_ok(j)) {
        return "bare & in an attribute at " + std::to_string(j);
      }
    }
    if (j >= xml.size()) return "unterminated tag " + name;
    const bool self_closing = xml[j - 1] == '/';
    if (closing) {
      if (open.empty() || open.back() != name) return "mismatched </" + name + ">";
      open.pop_back();
    } else if (!self_closing) {
      if (open.empty() && root_seen) return "second root element " + name;
      root_seen = true;
      open.push_back(name);
    }
    i = j;
  }
  if (!open.empty()) return "unclosed <" + open.back() + ">";
  if (!root_seen) return "no root element";
  return "";
}

Weights ManyWeights() {
  Weights w;
  for (int i = 0; i < 30; ++i) {
    // Deterministic spread over (0, 1], some below the threshold.
    w.emplace_back("measure-part-" + std::to_string(i) + (i % 3 == 0 ? "-circ-incr" : "-decr"),
                   std::fmod(0.37 * i + 0.11, 1.0));
  }
  return w;
}

TEST(TagCloud, OneTextElementPerWeightAboveTheThreshold) {
  const Weights weights = {{"gender-male", 1.0},      {"weight-max", 0.9}, {"muscle-max", 0.3},
                           {"height-max", 0.06},      {"age-old", 0.05},   {"race-asian", 0.04},
                           {"proportions-ideal", 0.0}};
  const std::string svg = TagCloudSvg(weights);
  EXPECT_EQ(Count(svg, "<text "), 4);
  EXPECT_EQ(Count(svg, "class=\"tag\""), 4);
  EXPECT_NE(svg.find(">height-max</text>"), std::string::npos);
  EXPECT_EQ(svg.find(">age-old</text>"), std::string::npos) << "at the threshold: not above it";
  EXPECT_EQ(XmlProblem(svg), "");
  TagCloudOptions options;
  options.threshold = 0.5;
  EXPECT_EQ(Count(TagCloudSvg(weights, options), "<text "), 2);
}

TEST(TagCloud, LargerWeightGetsALargerFontAndComesFirst) {
  const Weights weights = ManyWeights();
  const TagCloudOptions options;
  const std::vector<TagBox> boxes = LayoutTagCloud(weights, options);
  ASSERT_GT(boxes.size(), 20u);
  for (std::size_t i = 1; i < boxes.size(); ++i) {
    EXPECT_GT(boxes[i - 1].weight, boxes[i].weight);
    EXPECT_GT(boxes[i - 1].font_px, boxes[i].font_px);
  }
  const std::vector<TagBox> ends = LayoutTagCloud(Weights{{"one", 1.0}, {"tiny", 0.0501}}, options);
  ASSERT_EQ(ends.size(), 2u);
  EXPECT_DOUBLE_EQ(ends[0].font_px, options.max_font_px);
  EXPECT_NEAR(ends[1].font_px, options.min_font_px, 0.01);
  // The heaviest word sits at the centre of the spiral.
  EXPECT_DOUBLE_EQ(ends[0].center_x, 0.0);
  EXPECT_DOUBLE_EQ(ends[0].center_y, 0.0);
  // The box estimate grows with the characters and the font.
  EXPECT_NEAR(ends[0].width, 3 * options.char_width_em * options.max_font_px, 1e-9);
  EXPECT_NEAR(ends[0].height, options.line_height_em * options.max_font_px, 1e-9);
}

TEST(TagCloud, NoTwoBoxesOverlap) {
  const TagCloudOptions options;
  const std::vector<TagBox> boxes = LayoutTagCloud(ManyWeights(), options);
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    for (std::size_t j = i + 1; j < boxes.size(); ++j) {
      const bool apart_x = std::abs(boxes[i].center_x - boxes[j].center_x) >=
                           (boxes[i].width + boxes[j].width) / 2 + options.padding_px;
      const bool apart_y = std::abs(boxes[i].center_y - boxes[j].center_y) >=
                           (boxes[i].height + boxes[j].height) / 2 + options.padding_px;
      EXPECT_TRUE(apart_x || apart_y) << boxes[i].name << " and " << boxes[j].name;
    }
  }
}

TEST(TagCloud, LayoutIsDeterministicAndIndependentOfInputOrder) {
  Weights weights = ManyWeights();
  const std::string svg = TagCloudSvg(weights);
  std::reverse(weights.begin(), weights.end());
  EXPECT_EQ(TagCloudSvg(weights), svg);
}

TEST(TagCloud, NamesAreXmlEscaped) {
  const Weights weights = {{"a<b&\"c'>", 0.5}};
  const std::string svg = TagCloudSvg(weights);
  EXPECT_NE(svg.find(">a&lt;b&amp;&quot;c&#39;&gt;</text>"), std::string::npos) << svg;
  EXPECT_EQ(svg.find("a<b"), std::string::npos);
  EXPECT_EQ(XmlProblem(svg), "");
}

TEST(TagCloud, EmptyInputGivesAValidSvgWithANote) {
  for (const Weights& weights : {Weights{}, Weights{{"age-old", 0.01}}}) {
    const std::string svg = TagCloudSvg(weights);
    EXPECT_EQ(XmlProblem(svg), "");
    EXPECT_EQ(Count(svg, "class=\"tag\""), 0);
    EXPECT_EQ(Count(svg, "class=\"note\""), 1);
    EXPECT_NE(svg.find("No blendshape weight above 0.050"), std::string::npos);
  }
}

TEST(TagCloud, WritesTheSvgAtomicallyAndRejectsBadInput) {
  const testing::TempFolder folder;
  const Weights weights = {{"gender-female", 0.7}};
  WriteTagCloudSvg(folder.File("tags.svg"), weights);
  std::ifstream in(folder.File("tags.svg"));
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), TagCloudSvg(weights));
  EXPECT_EQ(folder.Entries(), 1);
  EXPECT_THROW(WriteTagCloudSvg(folder.File("missing/tags.svg"), weights), InputError);
  const Weights nan = {{"weight-max", std::nan("")}};
  try {
    TagCloudSvg(nan);
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("weight-max"), std::string::npos) << e.what();
  }
  TagCloudOptions options;
  options.min_font_px = 30;
  options.max_font_px = 20;
  EXPECT_THROW(TagCloudSvg(weights, options), InputError);
}

}  // namespace
}  // namespace bodies

// The answers of an external stack (docs/stack-protocol.md), parsed and checked apart
// from any process: what a correct belief becomes, and what each wrong field is called.

#include "stack_protocol.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace scenecheck::harness {
namespace {

using json = nlohmann::json;

json Answer(const std::vector<json>& objects, const std::vector<json>& facts, int index = 4) {
  return {{"type", "belief"}, {"index", index}, {"objects", json(objects)}, {"facts", json(facts)}};
}

json Box(int id, double z) {
  return {{"id", id}, {"center", {1.0, 0.0, z}}, {"size", {0.05, 0.05, 0.05}}};
}

std::string ErrorOf(const json& answer, int index = 4) {
  double compute_ms = 0.0;
  try {
    ParseStackBelief(answer, index, &compute_ms);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(StackProtocolTest, ABeliefBecomesObjectsAndTheFactsTheHarnessCompares) {
  json a = Box(7, 0.745);
  a["yaw"] = 0.3;
  a["type"] = "red_block";
  a["colour"] = "red";
  a["confidence"] = 0.75;
  json answer = Answer({a, Box(9, 0.795), Box(2, 0.745)},
                       {"on(9,7)", "stable(9,7)", "on_table(7)", "on_table(2)", "clear(9)",
                        "clear(2)", "near(7,2)", "handempty"});
  answer["compute_ms"] = 3.5;
  double compute_ms = 0.0;
  const Belief b = ParseStackBelief(answer, 4, &compute_ms);
  EXPECT_DOUBLE_EQ(compute_ms, 3.5);
  ASSERT_EQ(b.objects.size(), 3u);
  EXPECT_EQ(b.objects[0].id, 7);
  EXPECT_DOUBLE_EQ(b.objects[0].box_W.yaw_rad, 0.3);
  EXPECT_EQ(b.objects[0].type, "red_block");
  EXPECT_DOUBLE_EQ(b.objects[0].confidence, 0.75);
  EXPECT_DOUBLE_EQ(b.objects[1].confidence, 1.0);  // absent: certain
  EXPECT_FALSE(b.objects[1].type.has_value());
  const auto name = [](int id) { return "o" + std::to_string(id); };
  EXPECT_EQ(kb::ToFacts(b.relations, name),
            (std::vector<std::string>{"clear(o2)", "clear(o9)", "handempty", "near(o2,o7)",
                                      "on(o9,o7)", "on_table(o2)", "on_table(o7)",
                                      "stable(o9,o7)"}));
}

TEST(StackProtocolTest, AnOnWithoutStableIsUnstableAndHoldingMakesTheObjectHeld) {
  const Belief b = [] {
    double ms = 0.0;
    return ParseStackBelief(Answer({Box(1, 0.8), Box(2, 0.75), Box(3, 1.0)},
                                   {"on(1,2)", "holding(3)"}),
                            4, &ms);
  }();
  ASSERT_EQ(b.relations.on.size(), 1u);
  EXPECT_FALSE(b.relations.on[0].stable);
  EXPECT_TRUE(b.objects[2].held);
  EXPECT_EQ(b.relations.held, std::vector<int>{3});
  const auto name = [](int id) { return std::to_string(id); };
  const auto facts = kb::ToFacts(b.relations, name);
  EXPECT_EQ(std::count(facts.begin(), facts.end(), "handempty"), 0);
}

TEST(StackProtocolTest, EachWrongFieldIsNamed) {
  EXPECT_EQ(ErrorOf(Answer({Box(1, 0.8)}, {"handempty"}), 5), "the answer's \"index\" is not 5");
  EXPECT_EQ(ErrorOf({{"type", "frame"}, {"index", 4}}), "the answer has no \"type\": \"belief\"");
  EXPECT_EQ(ErrorOf(Answer({Box(1, 0.8)}, {"atop(1,1)"})),
            "fact 'atop(1,1)': unknown predicate (on, stable, on_table, on_ground, clear, near, "
            "holding, handempty)");
  EXPECT_EQ(ErrorOf(Answer({Box(1, 0.8)}, {"on(1,4)"})), "fact 'on(1,4)': no object has id 4");
  EXPECT_EQ(ErrorOf(Answer({Box(1, 0.8)}, {"clear(1,1)"})),
            "fact 'clear(1,1)': clear takes 1 object(s)");
  EXPECT_EQ(ErrorOf(Answer({Box(1, 0.8)}, {"clear(a)"})),
            "fact 'clear(a)': 'a' is not an object id (a whole number)");
  EXPECT_EQ(ErrorOf(Answer({Box(1, 0.8), Box(2, 0.9)}, {"stable(2,1)"})),
            "fact 'stable(2,1)' without on(2,1)");
  EXPECT_EQ(ErrorOf(Answer({Box(1, 0.8), Box(1, 0.9)}, {})), "two objects have id 1");
  json far = Box(1, 0.8);
  far["confidence"] = 1.5;
  EXPECT_EQ(ErrorOf(Answer({far}, {})), "objects[0].confidence is not in [0, 1]");
  json flat = Box(1, 0.8);
  flat["size"] = {0.1, 0.1};
  EXPECT_EQ(ErrorOf(Answer({flat}, {})), "objects[0].size is not an array of 3 numbers");
  EXPECT_EQ(ErrorOf(Answer({}, {7})), "\"facts\" holds 7, not a string");
}

TEST(StackProtocolTest, ALineThatIsNotOneJsonObjectIsMalformed) {
  EXPECT_NO_THROW(ParseStackMessage("{\"type\": \"belief\"}"));
  try {
    ParseStackMessage("belief: nothing {");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind("malformed JSON (", 0), 0u) << e.what();
  }
  EXPECT_THROW(ParseStackMessage("[1, 2]"), std::invalid_argument);
}

TEST(StackProtocolTest, HelloMustNameTheProtocolVersion) {
  EXPECT_NO_THROW(CheckStackHello({{"type", "hello"}, {"protocol", 1}}));
  EXPECT_THROW(CheckStackHello({{"type", "hello"}}), std::invalid_argument);
  EXPECT_THROW(CheckStackHello({{"type", "belief"}, {"protocol", 1}}), std::invalid_argument);
  EXPECT_THROW(CheckStackHello({{"type", "hello"}, {"protocol", 2}}), std::invalid_argument);
}

}  // namespace
}  // namespace scenecheck::harness

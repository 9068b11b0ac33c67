#include "experiments/case_file.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/errors.h"

namespace torsomorph {
namespace {

using nlohmann::json;

// A valid case: 17 vertebrae 80 px apart, frontal and sagittal views.
json valid_case() {
  json c;
  c["format"] = "torsomorph-case/1";
  c["id"] = "T01";
  c["subject"] = {{"sex", "F"}, {"age_years", 13}};
  c["radiographs"]["frontal"] = {{"mm_per_px", 0.3}, {"patient_left", "image_right"}};
  c["radiographs"]["sagittal"] = {{"ruler", {{"points", {{100, 400}, {100, 733.3333}}}, {"length_mm", 100}}},
                                  {"patient_anterior", "image_left"}};
  const char* names[] = {"T1", "T2", "T3", "T4", "T5", "T6", "T7", "T8", "T9", "T10", "T11", "T12", "L1", "L2", "L3", "L4", "L5"};
  for (int i = 0; i < 17; ++i) {
    const double v = 400 + 80 * i;
    c["vertebrae"][names[i]]["frontal"] = {{"center", {800, v}}, {"endplate", {{780, v - 10}, {820, v - 10}}}};
    c["vertebrae"][names[i]]["sagittal"] = {{"center", {640, v + 5}}, {"endplate", {{625, v - 5}, {655, v - 5}}}};
  }
  c["pelvis"]["frontal"] = {{"iliac_crests", {{600, 1700}, {1000, 1702}}}, {"sacrum_center", {800, 1800}}};
  c["rib_cage_width"] = {{"level", 6}, {"frontal", {{500, 900}, {1100, 905}}}};
  c["curves"] = json::array({{{"region", "main_thoracic"}, {"cobb_deg", 20.0}, {"upper_end", "T5"}, {"lower_end", "T11"}, {"apex", "T8"}}});
  c["measurements"] = {{"MT_Cobb_deg", 20}};
  return c;
}

void expect_error(const json& c, const std::string& message) {
  try {
    parse_case(c.dump(), "case.json");
    FAIL() << "accepted: " << message;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "case.json");
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

TEST(CaseFile, ParsesAValidCase) {
  const CaseFile c = parse_case(valid_case().dump(), "case.json");
  EXPECT_EQ(c.id, "T01");
  EXPECT_EQ(c.levels().size(), 17u);
  EXPECT_EQ(c.levels().front(), "T1");
  EXPECT_DOUBLE_EQ(c.frontal.mm_per_px, 0.3);
  EXPECT_EQ(c.frontal.direction, 1);
  ASSERT_TRUE(c.sagittal);
  EXPECT_NEAR(c.sagittal->mm_per_px, 0.3, 1e-6);
  EXPECT_EQ(c.sagittal->direction, -1);
  EXPECT_TRUE(c.sagittal->from_ruler);
  ASSERT_EQ(c.curves.size(), 1u);
  EXPECT_EQ(c.curves[0].neutral[0], "T5");
  EXPECT_EQ(c.measurements.at("MT_Cobb_deg"), 20.0);
  EXPECT_TRUE(c.pelvis->iliac_crests.has_value());
}

TEST(CaseFile, MissingPartsAreAllowed) {
  json c = valid_case();
  c["radiographs"].erase("sagittal");
  for (auto& v : c["vertebrae"]) v.erase("sagittal");
  c.erase("pelvis");
  c.erase("rib_cage_width");
  c.erase("curves");
  c["vertebrae"].erase("T2");
  c["vertebrae"]["T3"].erase("frontal");
  const CaseFile f = parse_case(c.dump(), "case.json");
  EXPECT_FALSE(f.sagittal);
  EXPECT_EQ(f.levels().size(), 16u);
  EXPECT_FALSE(f.vertebrae.at("T3").frontal);
}

TEST(CaseFile, RejectsEveryErrorOfTheSpecWithFileAndPath) {
  expect_error(json::object(), "format: is required but missing");
  json c = valid_case();
  c["format"] = "torsomorph-case/9";
  expect_error(c, "format: unknown format");
  c = valid_case();
  c["radiographs"].erase("frontal");
  expect_error(c, "radiographs.frontal: is required but missing");
  c = valid_case();
  c["vertebrae"]["T7"]["frontal"]["endplate"][1] = c["vertebrae"]["T7"]["frontal"]["endplate"][0];
  expect_error(c, "case.json: vertebrae.T7.frontal.endplate[1]: is identical to the first point");
  c = valid_case();
  c["vertebrae"]["T13"] = c["vertebrae"]["T12"];
  expect_error(c, "vertebrae.T13: unknown vertebra 'T13'");
  c = valid_case();
  c["radiographs"]["frontal"]["mm_per_px"] = 0.0;
  expect_error(c, "radiographs.frontal.mm_per_px: must be positive");
  c = valid_case();
  c["radiographs"]["sagittal"]["ruler"]["length_mm"] = -5;
  expect_error(c, "radiographs.sagittal.ruler.length_mm: must be positive");
  c = valid_case();
  c["radiographs"]["frontal"]["ruler"] = {{"points", {{0, 0}, {0, 10}}}, {"length_mm", 3}};
  expect_error(c, "radiographs.frontal.mm_per_px: and ruler are both given");
  c = valid_case();
  c["radiographs"]["frontal"]["patient_left"] = "image_top";
  expect_error(c, "radiographs.frontal.patient_left: must be \"image_right\" or \"image_left\"");
  c = valid_case();
  std::swap(c["vertebrae"]["T4"]["frontal"]["center"], c["vertebrae"]["T5"]["frontal"]["center"]);
  expect_error(c, "vertebrae.T5.frontal.center: lies above T4");
  c = valid_case();
  c["vertebrae"]["T9"]["sagittal"]["center"][0] = nullptr;
  expect_error(c, "vertebrae.T9.sagittal.center[0]: must be a number");
  {
    // JSON has no infinity: an overflowing literal is refused as well.
    c["vertebrae"]["T9"]["sagittal"]["center"][0] = 123456.789;
    std::string text = c.dump();
    text.replace(text.find("123456.789"), 10, "1e999");
    try {
      parse_case(text, "case.json");
      FAIL() << "accepted an infinite coordinate";
    } catch (const InputError& e) {
      const std::string w = e.what();
      EXPECT_TRUE(w.find("finite") != std::string::npos || w.find("not valid JSON") != std::string::npos) << w;
    }
  }
  c = valid_case();
  for (const char* l : {"T1", "T2", "T3", "T4", "T5", "T6", "T7", "T8", "T9", "T10"}) c["vertebrae"].erase(l);
  expect_error(c, "vertebrae: at least 8 vertebrae need a frontal annotation, found 7");
  c = valid_case();
  c["vertebrae"]["L5"].erase("frontal");
  expect_error(c, "vertebrae.L5.frontal: is required for the highest and lowest annotated levels");
  c = valid_case();
  c["curves"][0]["apex"] = "L3";
  expect_error(c, "curves[0].apex: must lie between the end vertebrae");
  c = valid_case();
  c["vertebrae"]["T2"]["frontl"] = c["vertebrae"]["T2"]["frontal"];
  expect_error(c, "vertebrae.T2.frontl: unknown key");
  expect_error(json::parse("[1, 2]"), "must be an object");
  try {
    parse_case("{ \"format\": ", "bad.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.json: is not valid JSON"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_case("/nonexistent/case.json"), InputError);
}

}  // namespace
}  // namespace torsomorph

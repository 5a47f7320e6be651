#include "bluedart/proto/options.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace bluedart::proto {
namespace {

QueryParams query(std::initializer_list<std::pair<const std::string, std::string>> items) {
  return QueryParams(items);
}

TEST(SampleOptionsQuery, EmptyQueryGivesDefaults) {
  const auto options = parse_sample_options({});
  ASSERT_TRUE(options.has_value()) << options.error().message;
  EXPECT_EQ(*options, SampleOptions{});
}

TEST(SampleOptionsQuery, ReadsEveryParameter) {
  const auto options = parse_sample_options(query({{"samples", "2500"},
                                                   {"seed", "18446744073709551615"},
                                                   {"features", "false"},
                                                   {"adaptive", "0"},
                                                   {"exact", "1"},
                                                   {"unfolded", "true"},
                                                   {"fill", "false"},
                                                   {"relax", "4"},
                                                   {"spectrum", "true"},
                                                   {"runs", "3"},
                                                   {"format", "drc"}}));
  ASSERT_TRUE(options.has_value()) << options.error().message;
  EXPECT_EQ(options->samples, 2500u);
  EXPECT_EQ(options->seed, UINT64_MAX);
  EXPECT_FALSE(options->features);
  EXPECT_FALSE(options->adaptive);
  EXPECT_TRUE(options->exact);
  EXPECT_TRUE(options->unfolded);
  EXPECT_FALSE(options->fill);
  EXPECT_EQ(options->relax, 4);
  EXPECT_TRUE(options->spectrum);
  EXPECT_EQ(options->runs, 3);
  EXPECT_EQ(options->format, PointFormat::kDraco);
}

struct BadQuery {
  std::string name;
  std::string value;
  std::string expected_in_message;
};

class SampleOptionsQueryErrors : public ::testing::TestWithParam<BadQuery> {};

TEST_P(SampleOptionsQueryErrors, RejectedNamingTheParameter) {
  const BadQuery& bad = GetParam();
  const auto options = parse_sample_options(query({{bad.name, bad.value}}));
  ASSERT_FALSE(options.has_value());
  EXPECT_EQ(options.error().code, error_code::kInvalidArgument);
  EXPECT_NE(options.error().message.find("'" + bad.name + "'"), std::string::npos)
      << options.error().message;
  EXPECT_NE(options.error().message.find(bad.expected_in_message), std::string::npos)
      << options.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    All, SampleOptionsQueryErrors,
    ::testing::Values(
        BadQuery{"samples", "0", "[1, 10000000]"}, BadQuery{"samples", "10000001", "[1, 10000000]"},
        BadQuery{"samples", "-5", "non-negative integer"}, BadQuery{"samples", "12abc", "'12abc'"},
        BadQuery{"samples", "", "non-negative integer"},
        BadQuery{"seed", "18446744073709551616", "non-negative integer"},
        BadQuery{"features", "yes", "'yes'"}, BadQuery{"exact", "TRUE", "'TRUE'"},
        BadQuery{"relax", "21", "[0, 20]"}, BadQuery{"relax", "-1", "non-negative integer"},
        BadQuery{"runs", "0", "[1, 64]"}, BadQuery{"runs", "65", "[1, 64]"},
        BadQuery{"format", "stl", "'stl'"}, BadQuery{"sample", "10", "unknown"},
        BadQuery{"Samples", "10", "unknown"}));

TEST(SampleOptionsQuery, RepeatedParameterIsRejected) {
  const auto options = parse_sample_options(query({{"seed", "1"}, {"seed", "2"}}));
  ASSERT_FALSE(options.has_value());
  EXPECT_NE(options.error().message.find("'seed'"), std::string::npos);
  EXPECT_NE(options.error().message.find("more than once"), std::string::npos);
}

TEST(SampleOptionsQuery, QueryRoundTripsThroughParser) {
  SampleOptions options;
  options.samples = 77;
  options.seed = 123456789012345ULL;
  options.features = false;
  options.exact = true;
  options.relax = 3;
  options.runs = 5;
  options.format = PointFormat::kPly;
  QueryParams params;
  for (const auto& [name, value] : to_query(options)) params.emplace(name, value);
  const auto parsed = parse_sample_options(params);
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
  EXPECT_EQ(*parsed, options);
  EXPECT_EQ(to_query_string(options).find(' '), std::string::npos);
}

TEST(SampleOptionsJson, RoundTrips) {
  SampleOptions options;
  options.samples = 4242;
  options.seed = UINT64_MAX;
  options.adaptive = false;
  options.unfolded = true;
  options.fill = false;
  options.relax = 20;
  options.spectrum = true;
  options.format = PointFormat::kDraco;
  const auto parsed = sample_options_from_json(to_json(options));
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
  EXPECT_EQ(*parsed, options);
}

TEST(SampleOptionsJson, AbsentFieldsKeepDefaults) {
  const auto parsed = sample_options_from_json(nlohmann::json::parse(R"({"samples": 10})"));
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
  SampleOptions expected;
  expected.samples = 10;
  EXPECT_EQ(*parsed, expected);
}

struct BadJson {
  std::string document;
  std::string field;
};

class SampleOptionsJsonErrors : public ::testing::TestWithParam<BadJson> {};

TEST_P(SampleOptionsJsonErrors, RejectedNamingTheField) {
  const auto parsed =
      sample_options_from_json(nlohmann::json::parse(GetParam().document), "options");
  ASSERT_FALSE(parsed.has_value());
  EXPECT_EQ(parsed.error().code, error_code::kInvalidArgument);
  EXPECT_NE(parsed.error().message.find("'options." + GetParam().field + "'"), std::string::npos)
      << parsed.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    All, SampleOptionsJsonErrors,
    ::testing::Values(
        BadJson{R"({"samples": "10"})", "samples"}, BadJson{R"({"samples": 0})", "samples"},
        BadJson{R"({"samples": 2.5})", "samples"}, BadJson{R"({"samples": -1})", "samples"},
        BadJson{R"({"seed": true})", "seed"}, BadJson{R"({"features": 1})", "features"},
        BadJson{R"({"runs": 100})", "runs"}, BadJson{R"({"format": "stl"})", "format"},
        BadJson{R"({"output": "mesh", "format": "xyz"})", "format"},
        BadJson{R"({"format": "obj"})", "format"}, BadJson{R"({"format": 3})", "format"},
        BadJson{R"({"colour": "blue"})", "colour"},
        BadJson{R"({"attributes": "uv,uv"})", "attributes"},
        BadJson{R"({"attributes": ["uv"]})", "attributes"}));

TEST(SampleOptionsJson, NonObjectIsRejected) {
  const auto parsed = sample_options_from_json(nlohmann::json::parse("[1, 2]"));
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("JSON object"), std::string::npos);
}

// --- attributes ---------------------------------------------------------------------------

TEST(AttributeList, ValidListsTakeTheirCanonicalForm) {
  const std::pair<std::string, std::string> cases[] = {
      {"auto", "auto"},
      {"none", "none"},
      {"all", "face,uv,color,material"},
      {"face", "face"},
      {"color,uv", "uv,color"},
      {"material,color,uv,face", "face,uv,color,material"},
  };
  for (const auto& [list, canonical] : cases) {
    const auto parsed = canonical_attribute_list(list);
    ASSERT_TRUE(parsed.has_value()) << list << ": " << parsed.error().message;
    EXPECT_EQ(*parsed, canonical) << list;
    // Canonical text is a fixed point.
    EXPECT_EQ(canonical_attribute_list(*parsed).value_or("?"), canonical);
  }
  EXPECT_EQ(attribute_items("uv,color"), (std::vector<std::string>{"uv", "color"}));
  EXPECT_TRUE(attribute_items("auto").empty());
  EXPECT_TRUE(attribute_items("none").empty());
}

TEST(AttributeList, BadItemsAreNamed) {
  const std::pair<std::string, std::string> cases[] = {
      {"uv,colour", "'colour'"},  // the bad item, quoted
      {"UV", "'UV'"},             // case matters
      {"", "empty item"},
      {"uv,", "empty item"},
      {",uv", "empty item"},
      {"uv,,color", "empty item"},
      {"uv, color", "' color'"},  // no blanks
      {"uv,uv", "'uv' given twice"},
      {"face,color,face", "'face' given twice"},
      {"auto,uv", "'auto' stands alone"},
      {"none,face", "'none' stands alone"},
      {"all,all", "'all' stands alone"},
  };
  for (const auto& [list, expected] : cases) {
    const auto parsed = canonical_attribute_list(list);
    ASSERT_FALSE(parsed.has_value()) << "'" << list << "' was accepted as " << *parsed;
    EXPECT_EQ(parsed.error().code, error_code::kInvalidArgument);
    EXPECT_NE(parsed.error().message.find(expected), std::string::npos)
        << list << ": " << parsed.error().message;
  }
}

TEST(AttributeList, QueryParameterIsParsedAndErrorsNameIt) {
  const auto parsed = parse_sample_options(query({{"attributes", "color,face"}}));
  ASSERT_TRUE(parsed.has_value()) << parsed.error().message;
  EXPECT_EQ(parsed->attributes, "face,color");
  EXPECT_EQ(parse_sample_options({})->attributes, "auto");  // the default

  const auto bad = parse_sample_options(query({{"attributes", "uv,normals"}}));
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("parameter 'attributes'"), std::string::npos)
      << bad.error().message;
  EXPECT_NE(bad.error().message.find("'normals'"), std::string::npos) << bad.error().message;

  const auto repeated =
      parse_sample_options(query({{"attributes", "uv"}, {"attributes", "color"}}));
  ASSERT_FALSE(repeated.has_value());
  EXPECT_NE(repeated.error().message.find("'attributes': given more than once"), std::string::npos)
      << repeated.error().message;

  SampleOptions options;
  options.attributes = "uv,face";  // not canonical: validate() accepts any valid list
  EXPECT_TRUE(validate(options).has_value());
  options.attributes = "texture";
  ASSERT_FALSE(validate(options).has_value());
  EXPECT_NE(validate(options).error().message.find("'attributes'"), std::string::npos);
}

TEST(AttributeList, RoundTripsThroughQueryAndJson) {
  SampleOptions options;
  options.attributes = "face,material";
  QueryParams params;
  for (const auto& [name, value] : to_query(options)) params.emplace(name, value);
  EXPECT_EQ(parse_sample_options(params)->attributes, "face,material");
  EXPECT_NE(to_query_string(options).find("attributes=face%2Cmaterial"), std::string::npos);
  // "auto" is the default and is not sent (servers before the attribute stage refuse it).
  EXPECT_EQ(to_query_string(SampleOptions{}).find("attributes"), std::string::npos);
  const auto json = to_json(options);
  EXPECT_EQ(json.at("attributes"), "face,material");
  EXPECT_EQ(sample_options_from_json(json)->attributes, "face,material");
  // Documents stored before the attribute stage have no field: "auto".
  nlohmann::json old = json;
  old.erase("attributes");
  EXPECT_EQ(sample_options_from_json(old)->attributes, "auto");
}

TEST(PointFormat, NamesRoundTrip) {
  for (const PointFormat format :
       {PointFormat::kGlb, PointFormat::kPly, PointFormat::kDraco, PointFormat::kXyz}) {
    EXPECT_EQ(point_format_from_string(to_string(format)), format);
    EXPECT_FALSE(media_type(format).empty());
  }
  EXPECT_FALSE(point_format_from_string("GLB").has_value());
  // Mesh-only names are not point formats.
  EXPECT_FALSE(point_format_from_string("obj").has_value());
  EXPECT_FALSE(point_format_from_string("off").has_value());
}

TEST(OutputFormat, EveryNameRoundTripsAndEachKindTakesItsOwn) {
  const OutputFormat all[] = {OutputFormat::kGlb, OutputFormat::kPly, OutputFormat::kDraco,
                              OutputFormat::kXyz, OutputFormat::kObj, OutputFormat::kOff};
  for (const OutputFormat format : all) {
    EXPECT_EQ(output_format_from_string(to_string(format)), format);
    // Every format suits at least one kind; glb and ply suit both.
    const bool points = can_encode(OutputKind::kPoints, format);
    const bool mesh = can_encode(OutputKind::kMesh, format);
    EXPECT_TRUE(points || mesh) << to_string(format);
    EXPECT_EQ(points && mesh, format == OutputFormat::kGlb || format == OutputFormat::kPly);
  }
  EXPECT_FALSE(can_encode(OutputKind::kMesh, OutputFormat::kXyz));
  EXPECT_FALSE(can_encode(OutputKind::kMesh, OutputFormat::kDraco));
  EXPECT_FALSE(can_encode(OutputKind::kPoints, OutputFormat::kObj));
  EXPECT_FALSE(output_format_from_string("stl").has_value());
  EXPECT_EQ(output_kind_from_string("mesh"), OutputKind::kMesh);
  EXPECT_EQ(output_kind_from_string(to_string(OutputKind::kPoints)), OutputKind::kPoints);
  EXPECT_FALSE(output_kind_from_string("Mesh").has_value());
}

TEST(RemeshOptions, QueryParametersAreReadAndCheckedNamingThem) {
  const auto options = parse_sample_options(
      {{"output", "mesh"}, {"flip_sweeps", "7"}, {"smoothing_iterations", "2"}, {"format", "off"}});
  ASSERT_TRUE(options.has_value()) << options.error().message;
  EXPECT_EQ(options->output, OutputKind::kMesh);
  EXPECT_EQ(options->flip_sweeps, 7);
  EXPECT_EQ(options->smoothing_iterations, 2);
  EXPECT_EQ(options->format, OutputFormat::kOff);
  EXPECT_TRUE(check_output_format(*options).has_value());
  const std::pair<QueryParams, std::string> bad[] = {
      {{{"flip_sweeps", "101"}}, "parameter 'flip_sweeps': must be in [0, 100], got 101"},
      {{{"flip_sweeps", "-2"}}, "parameter 'flip_sweeps'"},
      {{{"smoothing_iterations", "51"}}, "parameter 'smoothing_iterations': must be in [0, 50]"},
      {{{"output", "surface"}}, "parameter 'output': expected points or mesh, got 'surface'"},
      {{{"format", "stl"}}, "parameter 'format': expected glb, ply, drc, xyz, obj or off"},
  };
  for (const auto& [query, expected] : bad) {
    const auto parsed = parse_sample_options(query);
    ASSERT_FALSE(parsed.has_value()) << expected;
    EXPECT_EQ(parsed.error().code, error_code::kInvalidArgument);
    EXPECT_NE(parsed.error().message.find(expected), std::string::npos) << parsed.error().message;
  }
  SampleOptions out_of_range;
  out_of_range.smoothing_iterations = 99;
  ASSERT_FALSE(validate(out_of_range).has_value());
  EXPECT_NE(validate(out_of_range).error().message.find("field 'smoothing_iterations'"),
            std::string::npos);
}

TEST(RemeshOptions, FormatsTheOutputCannotTakeAreUnsupportedNamingThem) {
  SampleOptions options;
  options.output = OutputKind::kMesh;
  options.format = OutputFormat::kXyz;
  auto refused = check_output_format(options);
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().code, error_code::kUnsupported);
  EXPECT_EQ(refused.error().message,
            "parameter 'format': 'xyz' is a point-set format; output=mesh is written as glb, "
            "ply, obj or off");
  options.output = OutputKind::kPoints;
  options.format = OutputFormat::kObj;
  refused = check_output_format(options);
  ASSERT_FALSE(refused.has_value());
  EXPECT_EQ(refused.error().message,
            "parameter 'format': 'obj' is a mesh format; output=points is written as glb, ply, "
            "drc or xyz");
}

TEST(RemeshOptions, RoundTripThroughQueryAndJsonAndDefaultsAreNotSent) {
  SampleOptions options;
  options.output = OutputKind::kMesh;
  options.flip_sweeps = 0;
  options.smoothing_iterations = 4;
  options.format = OutputFormat::kObj;
  QueryParams query;
  for (const auto& [name, value] : to_query(options)) query.emplace(name, value);
  EXPECT_EQ(parse_sample_options(query).value(), options);
  EXPECT_EQ(sample_options_from_json(to_json(options)).value(), options);
  // Servers before output=mesh refuse unknown parameters: the defaults are left out.
  const std::string plain = to_query_string(SampleOptions{});
  for (const char* name : {"output", "flip_sweeps", "smoothing_iterations"}) {
    EXPECT_EQ(plain.find(name), std::string::npos) << name;
  }
  // Documents stored before output=mesh have none of the fields: points, 20 sweeps, none.
  nlohmann::json old = to_json(SampleOptions{});
  for (const char* name : {"output", "flip_sweeps", "smoothing_iterations"}) old.erase(name);
  EXPECT_EQ(sample_options_from_json(old).value(), SampleOptions{});
  nlohmann::json wrong = to_json(options);
  wrong["flip_sweeps"] = 500;
  const auto parsed = sample_options_from_json(wrong, "options");
  ASSERT_FALSE(parsed.has_value());
  EXPECT_NE(parsed.error().message.find("'options.flip_sweeps'"), std::string::npos)
      << parsed.error().message;
}

}  // namespace
}  // namespace bluedart::proto

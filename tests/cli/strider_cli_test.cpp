// Runs the real strider binary.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

using Catch::Matchers::Contains;

namespace {

struct Run {
  int exit_code;
  std::string output;  // stdout and stderr together
};

Run strider(const std::string& arguments) {
  const std::string command = std::string(STRIDER_CLI) + " " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::string output;
  std::array<char, 4096> buffer{};
  while (const std::size_t n = std::fread(buffer.data(), 1, buffer.size(), pipe)) output.append(buffer.data(), n);
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

}  // namespace

TEST_CASE("strider --help and every subcommand's --help succeed") {
  for (const char* arguments : {"--help", "info --help", "fk --help", "walk --help", "gait-report --help"}) {
    const Run run = strider(arguments);
    CHECK(run.exit_code == 0);
    CHECK_THAT(run.output, Contains("usage: strider"));
  }
  CHECK_THAT(strider("fk --help").output, Contains("--euler JOINT=X,Y,Z"));
}

TEST_CASE("strider info prints the embedded humanoid's tree and height") {
  const Run run = strider("info");
  CHECK(run.exit_code == 0);
  CHECK_THAT(run.output, Contains("humanoid  Little"));
  CHECK_THAT(run.output, Contains("height    7.3858 model units"));
  CHECK_THAT(run.output, Contains("      l_knee                  0.4446  2.2778  0.1441 x[0.0000, 3.0000]"));
}

TEST_CASE("strider info reads a file in a given frame") {
  const Run run = strider(std::string("info ") + STRIDER_MODELS_DIR + "/little.xml --up -z --forward=+x");
  CHECK(run.exit_code == 0);
  CHECK_THAT(run.output, Contains("height    7.3858 model units"));
}

TEST_CASE("strider fk prints world positions of the given pose as JSON") {
  const Run run = strider("fk --euler l_hip=-1.5707963267948966,0,0 --root 0,1,0");
  REQUIRE(run.exit_code == 0);
  const auto out = nlohmann::json::parse(run.output);
  CHECK(out["humanoid"] == "Little");
  REQUIRE(out["joints"].size() == 25);
  for (const auto& joint : out["joints"]) {
    if (joint["name"] != "l_knee") continue;
    // the thigh (0, -2.0142, 0.1446) turned forward by -pi/2 about x, then lifted by the root translation
    CHECK(joint["position"][0].get<double>() == Approx(0.4446).margin(1e-12));
    CHECK(joint["position"][1].get<double>() == Approx(4.2920 + 0.1446 + 1).margin(1e-12));
    CHECK(joint["position"][2].get<double>() == Approx(-0.0005 + 2.0142).margin(1e-12));
  }
}

TEST_CASE("strider fk samples a random pose within limits") {
  const Run first = strider("fk --random 42");
  REQUIRE(first.exit_code == 0);
  CHECK(nlohmann::json::parse(first.output)["joints"].size() == 25);
  CHECK(strider("fk --random 42").output == first.output);
  CHECK(strider("fk --random 43").output != first.output);
}

TEST_CASE("bad arguments give a clear message and exit code 2") {
  const auto expect_usage_error = [](const std::string& arguments, const std::string& message) {
    const Run run = strider(arguments);
    CHECK(run.exit_code == 2);
    CHECK_THAT(run.output, Contains(message));
  };
  expect_usage_error("", "strider: missing command");
  expect_usage_error("run", "strider: unknown command \"run\"");
  expect_usage_error("walk --cadence 200", "step_frequency 200 steps/min");
  expect_usage_error("walk --fps 0", "strider: --fps: must be in (0, 1000]");
  expect_usage_error("fk --bogus", "strider: unknown option \"--bogus\"");
  expect_usage_error("fk --euler", "strider: --euler: missing value");
  expect_usage_error("fk --euler l_tail=0,0,0", "strider: --euler: no joint \"l_tail\" in Little");
  expect_usage_error("fk --euler l_knee=1,2", "strider: --euler: expected 3 comma-separated numbers, got 2");
  expect_usage_error("fk --euler l_knee=1,x,2", "strider: --euler: \"x\" is not a finite number");
  expect_usage_error("fk --quat l_knee=0,0,0,0", "strider: --quat: the quaternion is zero");
  expect_usage_error("fk --random -1", "strider: --random: \"-1\" is not a non-negative integer");
  expect_usage_error("info --up q", "strider: --up: \"q\" is not one of +x -x +y -y +z -z");
  expect_usage_error("info --up +y --forward -y", "--up and --forward must be perpendicular");
  expect_usage_error("info a.xml b.xml", "strider: more than one FILE: \"b.xml\"");
}

TEST_CASE("a model that cannot be loaded exits 1 with the loader's message") {
  const Run run = strider("info /nonexistent.xml");
  CHECK(run.exit_code == 1);
  CHECK_THAT(run.output, Contains("strider: /nonexistent.xml: cannot read"));
}

TEST_CASE("strider walk prints frames at the asked rate as JSON") {
  const Run run = strider("walk --seconds 0.5 --fps 30");
  REQUIRE(run.exit_code == 0);
  const auto out = nlohmann::json::parse(run.output);
  CHECK(out["joints"].size() == 25);
  REQUIRE(out["frames"].size() == 16);
  CHECK(out["frames"][15]["time"].get<double>() == Approx(0.5));
  CHECK(out["frames"][3]["rotations"].size() == 25);
  CHECK(out["gait"]["step_frequency"].get<double>() == Approx(110.0));
}

TEST_CASE("strider walk writes BVH") {
  const std::string path = "/tmp/strider_cli_walk_test.bvh";
  const Run run = strider("walk --seconds 0.25 --fps 20 --bvh " + path);
  REQUIRE(run.exit_code == 0);
  std::FILE* file = std::fopen(path.c_str(), "r");
  REQUIRE(file != nullptr);
  std::array<char, 10> start{};
  CHECK(std::fread(start.data(), 1, 9, file) == 9);
  std::fclose(file);
  std::remove(path.c_str());
  CHECK(std::string(start.data()) == "HIERARCHY");
}

namespace {

// A file in /tmp holding `text`, removed with the object.
struct TemporaryFile {
  std::string path;
  TemporaryFile(const std::string& name, const std::string& text) : path("/tmp/strider_cli_test_" + name) {
    std::FILE* file = std::fopen(path.c_str(), "w");
    REQUIRE(file != nullptr);
    std::fwrite(text.data(), 1, text.size(), file);
    std::fclose(file);
  }
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;
  ~TemporaryFile() { std::remove(path.c_str()); }
};

}  // namespace

TEST_CASE("strider motion prints the sample document's frames as JSON", "[motion_document]") {
  const Run run = strider(std::string("motion ") + STRIDER_MODELS_DIR + "/wave.motion.json --fps 10");
  REQUIRE(run.exit_code == 0);
  const auto out = nlohmann::json::parse(run.output);
  CHECK(out["humanoid"] == "Little");
  CHECK(out["duration"].get<double>() == 4.0);
  CHECK(out["joints"].size() == 25);
  REQUIRE(out["frames"].size() == 41);
  CHECK(out["frames"][40]["time"].get<double>() == Approx(4.0));
  CHECK(out["frames"][20]["rotations"].size() == 25);
  CHECK(out["frames"][20]["root_translation"].size() == 3);
  CHECK(strider(std::string("motion ") + STRIDER_MODELS_DIR + "/wave.motion.json --fps 10").output == run.output);
}

TEST_CASE("strider motion reads the humanoid from a file and writes BVH", "[motion_document]") {
  const std::string bvh = "/tmp/strider_cli_motion_test.bvh";
  const Run run = strider(std::string("motion ") + STRIDER_MODELS_DIR + "/wave.motion.json --humanoid " +
                          STRIDER_MODELS_DIR + "/little.xml --up -z --forward +x --fps 5 --bvh " + bvh);
  REQUIRE(run.exit_code == 0);
  std::FILE* file = std::fopen(bvh.c_str(), "r");
  REQUIRE(file != nullptr);
  std::array<char, 10> start{};
  CHECK(std::fread(start.data(), 1, 9, file) == 9);
  std::fclose(file);
  std::remove(bvh.c_str());
  CHECK(std::string(start.data()) == "HIERARCHY");
}

TEST_CASE("strider motion rejects a bad document with exit code 1 and the defect's path", "[motion_document]") {
  const TemporaryFile bad("bad.motion.json", R"({"format": "strider-motion", "version": 1, "duration": 1,
    "effectors": {"left_ankle": {"path": {"knots": [[0, 0, 0], [1, 2]]}, "distance": {"keys": [[0, 0], [1, 1]]}}}})");
  const Run run = strider("motion " + bad.path);
  CHECK(run.exit_code == 1);
  CHECK_THAT(run.output, Contains("strider: " + bad.path +
                                  ": $.effectors.left_ankle.path.knots[1]: expected an array of 3 numbers, got 2"));

  const TemporaryFile malformed("malformed.motion.json", "{\"format\": ");
  CHECK_THAT(strider("motion " + malformed.path).output, Contains(": $: expected JSON, got malformed text at byte"));
  CHECK(strider("motion /nonexistent.motion.json").exit_code == 1);
  CHECK_THAT(strider("motion /nonexistent.motion.json").output,
             Contains("strider: /nonexistent.motion.json: cannot read"));
}

TEST_CASE("strider motion needs a FILE and a sane frame rate", "[motion_document]") {
  const Run help = strider("motion --help");
  CHECK(help.exit_code == 0);
  CHECK_THAT(help.output, Contains("usage: strider motion FILE"));
  CHECK(strider("motion").exit_code == 2);
  CHECK_THAT(strider("motion").output, Contains("strider: motion: missing FILE"));
  CHECK_THAT(strider(std::string("motion ") + STRIDER_MODELS_DIR + "/wave.motion.json --fps 0").output,
             Contains("strider: --fps: must be in (0, 1000]"));
}

TEST_CASE("strider walk can start from standing and stop") {
  const Run run = strider("walk --from-standing --stop-after 1 --seconds 3 --fps 10 --json");
  REQUIRE(run.exit_code == 0);
  const auto frames = nlohmann::json::parse(run.output)["frames"];
  REQUIRE(frames.size() == 31);
  CHECK(frames[0]["root_translation"][0].get<double>() == 0.0);            // standing square at first
  CHECK(frames[29]["root_translation"] == frames[30]["root_translation"]);  // and at the end
  CHECK(frames[30]["root_translation"][2].get<double>() > 5.0);
  CHECK(strider("walk --json --bvh x.bvh").exit_code == 2);
}

TEST_CASE("strider gait-report prints the walk's figures and writes the report page") {
  const std::string out = "gait-report-test.html";
  std::remove(out.c_str());
  const Run run = strider("gait-report --cadence 100 --stance-knee-flexion 20 --out " + out);
  CHECK(run.exit_code == 0);
  CHECK_THAT(run.output, Contains("humanoid Little: 100.0 steps/min"));
  CHECK_THAT(run.output, Contains("against the normal gait: hip r 0."));
  CHECK_THAT(run.output, Contains("wrote " + out));
  std::FILE* file = std::fopen(out.c_str(), "rb");
  REQUIRE(file != nullptr);
  std::string page;
  std::array<char, 4096> buffer{};
  while (const std::size_t n = std::fread(buffer.data(), 1, buffer.size(), file)) page.append(buffer.data(), n);
  std::fclose(file);
  CHECK_THAT(page, Contains("<title>Gait report: Little</title>"));
  CHECK_THAT(page, Contains("asked 20.0"));  // the loading-response peak asked for
  std::remove(out.c_str());

  const Run no_out = strider("gait-report");
  CHECK(no_out.exit_code == 2);
  CHECK_THAT(no_out.output, Contains("gait-report: missing --out FILE"));
  const Run too_fast = strider("gait-report --cadence 200 --out x.html");
  CHECK(too_fast.exit_code == 2);
  CHECK_THAT(too_fast.output, Contains("above the maximum of 182 steps/min"));
}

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
  for (const char* arguments : {"--help", "info --help", "fk --help", "walk --help", "gait-report --help", "clip --help"}) {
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

TEST_CASE("strider info reads an H-Anim X3D file, noting what it leaves out") {
  const Run run = strider(std::string("info ") + STRIDER_TEST_DATA_DIR + "/hanim/JinLOA1.x3d");
  CHECK(run.exit_code == 0);
  CHECK_THAT(run.output, Contains("humanoid  JinLOA1"));
  CHECK_THAT(run.output, Contains("author    Jin Hoon Lee and Min Joo Lee"));
  CHECK_THAT(run.output, Contains("joints    18"));
  CHECK_THAT(run.output, Contains("height    1.2103 model units"));
  CHECK_THAT(run.output, Contains("humanoid_root"));
  CHECK_THAT(run.output, Contains("l_talocrural"));
  CHECK_THAT(run.output, Contains("/hanim/JinLOA1.x3d: ignored 18 Shape nodes (geometry)"));
}

namespace {

// The first `count` bytes of the file at `path`, which is removed.
std::string take_start(const std::string& path, std::size_t count) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  REQUIRE(file != nullptr);
  std::string start(count, '\0');
  start.resize(std::fread(start.data(), 1, count, file));
  std::fclose(file);
  std::remove(path.c_str());
  return start;
}

}  // namespace

TEST_CASE("strider walk and motion write glTF, binary or text by the file's extension", "[gltf]") {
  const std::string glb = "/tmp/strider_cli_walk_test.glb";
  REQUIRE(strider("walk --seconds 0.25 --fps 20 --gltf " + glb).exit_code == 0);
  CHECK(take_start(glb, 4) == "glTF");
  const std::string gltf = "/tmp/strider_cli_walk_test.GLTF";
  REQUIRE(strider("walk --seconds 0.25 --fps 20 --gltf " + gltf).exit_code == 0);
  CHECK(take_start(gltf, 9) == "{\"asset\":");
  const std::string motion = "/tmp/strider_cli_motion_test.glb";
  REQUIRE(strider(std::string("motion ") + STRIDER_MODELS_DIR + "/wave.motion.json --fps 5 --gltf " + motion).exit_code == 0);
  CHECK(take_start(motion, 4) == "glTF");

  const Run unknown = strider("walk --gltf walk.obj");
  CHECK(unknown.exit_code == 2);
  CHECK_THAT(unknown.output, Contains("--gltf: \"walk.obj\" ends in neither .glb (binary glTF) nor .gltf (glTF text)"));
  CHECK(strider("walk --json --gltf walk.glb").exit_code == 2);
  CHECK(strider("walk --positions --bvh walk.bvh").exit_code == 2);
  CHECK_THAT(strider("walk --help").output, Contains("--gltf FILE"));
  CHECK_THAT(strider("motion --help").output, Contains("--gltf OUT"));
}

TEST_CASE("strider walk --positions prints every joint's world position in each frame") {
  const Run run = strider("walk --seconds 0.5 --fps 10 --positions");
  REQUIRE(run.exit_code == 0);
  const auto frames = nlohmann::json::parse(run.output)["frames"];
  REQUIRE(frames.size() == 6);
  for (const auto& frame : frames) {
    REQUIRE(frame["positions"].size() == 25);
    const auto& root = frame["positions"][0];
    const auto& translation = frame["root_translation"];
    CHECK(root[0].get<double>() == Approx(translation[0].get<double>()));  // the Little's rest centre is x 0
    CHECK(root[1].get<double>() == Approx(3.8563 + translation[1].get<double>()));
  }
  CHECK_FALSE(nlohmann::json::parse(strider("walk --seconds 0.1 --fps 10").output)["frames"][0].contains("positions"));
}

TEST_CASE("strider reads a BVH capture as a humanoid, and plays its clip retargeted onto the Little", "[cli][clip]") {
  const std::string capture = std::string(STRIDER_TEST_DATA_DIR) + "/cmu_07_04_walk.bvh";
  const Run info = strider("info " + capture);
  REQUIRE(info.exit_code == 0);
  CHECK_THAT(info.output, Contains("joints    31"));
  CHECK_THAT(info.output, Contains("l_knee"));

  const Run clip = strider("clip " + capture + " --first-frame 1 --onto little --fps 30 --positions");
  REQUIRE(clip.exit_code == 0);
  const auto out = nlohmann::json::parse(clip.output);
  CHECK(out.at("humanoid") == "Little");
  CHECK(out.at("joints").size() == 25);
  CHECK(out.at("duration").get<double>() == Approx(448 * 0.0083333));
  CHECK(out.at("frames").size() == 112);  // 0 to 3.7333 s at 30 frames a second
  double lowest = 1e9;
  for (const auto& frame : out.at("frames")) {
    for (const auto& position : frame.at("positions")) lowest = std::min(lowest, position[1].get<double>());
  }
  CHECK(std::abs(lowest) < 0.03 * 7.3858);  // the Little's feet on the ground

  CHECK(strider("clip " + capture + " --first-frame 450").exit_code == 2);
  CHECK(strider("clip " + std::string(STRIDER_MODELS_DIR) + "/little.xml").exit_code == 1);
}

namespace {

// The number printed right after the first `label` in `text`.
double number_after(const std::string& text, const std::string& label) {
  const auto at = text.find(label);
  REQUIRE(at != std::string::npos);
  return std::stod(text.substr(at + label.size()));
}

}  // namespace

TEST_CASE("strider gait-report --clip measures a motion capture beside the walk, on one page") {
  const std::string clip_file = std::string(STRIDER_TEST_DATA_DIR) + "/cmu_07_04_walk.bvh";
  const std::string out = "/tmp/strider_cli_gait_report_clip.html";
  const Run run = strider("gait-report --cadence 81.8 --clip " + clip_file + " --first-frame 1 --clip-scale 0.056444 --out " + out);
  REQUIRE(run.exit_code == 0);
  CHECK_THAT(run.output, Contains("humanoid Little: 81.8 steps/min"));
  // The CMU walk as measured, in metres: slow, its knee more bent than the normal gait's.
  const auto at = run.output.find("clip cmu_07_04_walk.bvh: ");
  REQUIRE(at != std::string::npos);
  const std::string clip = run.output.substr(at);
  CHECK(number_after(clip, "clip cmu_07_04_walk.bvh: ") == Approx(81.8).margin(1.0));  // steps/min
  CHECK(number_after(clip, "step ") == Approx(0.646).margin(0.01));                     // m
  CHECK(number_after(clip, "units, ") == Approx(0.915).margin(0.02));                   // m/s
  CHECK(number_after(clip, "double support ") == Approx(12.5).margin(2.0));             // %
  CHECK(number_after(clip, "pelvis vertical ") == Approx(3.2).margin(0.3));             // % of height
  CHECK(number_after(clip, "hip r ") >= 0.95);
  CHECK(number_after(clip, "knee r ") == Approx(0.82).margin(0.03));
  CHECK(number_after(clip.substr(clip.find("knee r ")), "RMS ") == Approx(15.3).margin(1.0));  // degrees
  CHECK(number_after(clip, "ankle r ") == Approx(0.58).margin(0.05));
  CHECK_THAT(run.output, Contains("wrote " + out));
  const std::string page = take_start(out, 1 << 20);
  CHECK_THAT(page, Contains("<th>this walk</th><th>cmu_07_04_walk.bvh (recorded)</th><th>normal gait</th>"));
  CHECK_THAT(page, Contains("<td>81.8 steps/min</td><td>81.8 steps/min</td>"));
  CHECK_THAT(page, Contains(">recorded left</text>"));
  CHECK_THAT(page, Contains("id=\"contacts-recorded\""));

  CHECK_THAT(strider("gait-report --help").output, Contains("--clip FILE.bvh"));
  const Run alone = strider("gait-report --first-frame 1 --out x.html");
  CHECK(alone.exit_code == 2);
  CHECK_THAT(alone.output, Contains("need --clip FILE.bvh"));
  CHECK(strider("gait-report --clip " + clip_file + " --clip-up +z --out x.html").exit_code == 2);
  CHECK(strider("gait-report --clip " + clip_file + " --first-frame -1 --out x.html").exit_code == 2);
  const Run missing = strider("gait-report --clip /nonexistent/walk.bvh --out x.html");
  CHECK(missing.exit_code == 1);
  CHECK_THAT(missing.output, Contains("/nonexistent/walk.bvh"));
}

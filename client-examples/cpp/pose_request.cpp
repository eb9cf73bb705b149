// pose_request [HOST [PORT]]: asks striderd for an IK solve of the Little's left arm and prints the
// joint rotations it gives.
#include <cstdio>
#include <cstdlib>
#include <string>

#include <strider/client/client.h>

int main(int argc, char** argv) {
  using namespace strider::client;
  const Endpoint endpoint{argc > 1 ? argv[1] : "127.0.0.1", static_cast<unsigned short>(argc > 2 ? std::atoi(argv[2]) : 7600),
                          Transport::tcp};
  try {
    Client client(endpoint);
    const Vec3 goal = {1.1, 5.8, 1.4};  // model units, in front of the left shoulder
    const IkSolution solution = client.solve_ik("Little", "left_arm", goal, {{"swivel", {{"mode", "closest"}, {"angle", 0.0}}}});
    std::printf("left_arm to [%g, %g, %g]: %s, residual %.3g, swivel %.4f rad\n", goal[0], goal[1], goal[2],
                solution.reached ? "reached" : "not reached", solution.residual, solution.swivel);
    for (const auto& [joint, q] : solution.rotations) {
      std::printf("  %-12s [%.6f, %.6f, %.6f, %.6f]\n", joint.c_str(), q[0], q[1], q[2], q[3]);
    }
    return solution.reached ? 0 : 1;
  } catch (const ServerError& error) {
    std::fprintf(stderr, "pose_request: the server refused: %s\n", error.what());
  } catch (const ConnectionError& error) {
    std::fprintf(stderr, "pose_request: %s\n", error.what());
  }
  return 1;
}

// consumer PORT: asks striderd on 127.0.0.1:PORT for its humanoids and one IK solve.
#include <cstdio>
#include <cstdlib>

#include <strider/client/client.h>

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  strider::client::Client client({"127.0.0.1", static_cast<unsigned short>(std::atoi(argv[1])), strider::client::Transport::tcp});
  const auto solution = client.solve_ik(client.humanoids().at(0).name, "left_arm", {1.1, 5.8, 1.4});
  std::printf("reached %s with %zu joints\n", solution.reached ? "yes" : "no", solution.rotations.size());
  return solution.reached ? 0 : 1;
}

// The C++ side of peers.py: times Pinocchio's ABA on a free-flying base with one revolute joint,
// the model that peers.py builds from the URDF and passes on stdin (gravity; base mass, centre of
// mass, inertia about it; joint placement, axis; link mass, centre of mass, inertia), then q, v
// and tau. Prints the acceleration and the median time per call in ns over 51 batches of 20 000.
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/multibody.hpp>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <vector>

static pinocchio::Inertia read_inertia() {
  double m;
  Eigen::Vector3d c;
  Eigen::Matrix3d I;
  std::cin >> m >> c[0] >> c[1] >> c[2];
  for (int i = 0; i < 9; ++i) std::cin >> I(i / 3, i % 3);
  return pinocchio::Inertia(m, c, I);
}

int main() {
  pinocchio::Model model;
  Eigen::Vector3d g, p, axis;
  std::cin >> g[0] >> g[1] >> g[2];
  model.gravity.linear(g);
  auto root = model.addJoint(0, pinocchio::JointModelFreeFlyer(), pinocchio::SE3::Identity(), "root");
  model.appendBodyToJoint(root, read_inertia());
  std::cin >> p[0] >> p[1] >> p[2] >> axis[0] >> axis[1] >> axis[2];
  auto joint = model.addJoint(root, pinocchio::JointModelRevoluteUnaligned(axis),
                              pinocchio::SE3(Eigen::Matrix3d::Identity(), p), "shoulder");
  model.appendBodyToJoint(joint, read_inertia());
  pinocchio::Data data(model);
  Eigen::VectorXd q(model.nq), v(model.nv), tau(model.nv);
  for (int i = 0; i < model.nq; ++i) std::cin >> q[i];
  for (int i = 0; i < model.nv; ++i) std::cin >> v[i];
  for (int i = 0; i < model.nv; ++i) std::cin >> tau[i];
  if (!std::cin) return 2;
  const int batches = 51, per_batch = 20000;
  std::vector<double> t;
  for (int b = 0; b <= batches; ++b) {
    auto s = std::chrono::steady_clock::now();
    for (int k = 0; k < per_batch; ++k) {
      pinocchio::aba(model, data, q, v, tau);
      asm volatile("" : : "g"(data.ddq.data()) : "memory");
    }
    auto e = std::chrono::steady_clock::now();
    if (b > 0) t.push_back(std::chrono::duration<double, std::nano>(e - s).count() / per_batch);
  }
  std::sort(t.begin(), t.end());
  for (int i = 0; i < model.nv; ++i) std::printf("%.17g ", data.ddq[i]);
  std::printf("\n%.3f\n", t[t.size() / 2]);
}

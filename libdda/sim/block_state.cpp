// Block state and the exact geometry update of formulation 1.3.
#include "sim/block_state.h"

#include <cmath>

#include "assembly/terms.h"  // elastic_matrix

namespace dda {

std::vector<BlockState> initial_block_states(const Scene& scene) {
  std::vector<BlockState> out;
  out.reserve(scene.blocks.size());
  for (const Block& blk : scene.blocks) {
    BlockState b;
    b.shape = blk.shape;
    b.mass = mass_properties(b.shape);
    const Material& m = scene.materials.at(static_cast<size_t>(blk.material));
    b.density = m.density;
    b.elasticity = elastic_matrix(m.youngs_modulus, m.poisson_ratio);
    b.initial_centroid = b.mass.centroid;
    b.velocity.head<3>() = blk.velocity;  // D's layout: translation, then rotation (formulation 0)
    b.velocity.segment<3>(3) = blk.angular_velocity;
    out.push_back(std::move(b));
  }
  return out;
}

double block_box_size(const Polyhedron& shape) {
  if (shape.vertices.empty()) return 0;
  Vec3 lo = shape.vertices[0], hi = lo;
  for (const Vec3& v : shape.vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return (hi - lo).maxCoeff();
}

std::vector<BlockModel> resolve_block_models(const Scene& scene, const RunControl& rc, double penalty) {
  std::vector<BlockModel> out;
  out.reserve(scene.blocks.size());
  for (const Block& b : scene.blocks) {
    BlockModel m = rc.block_model == BlockModelChoice::Rigid ? BlockModel::Rigid : BlockModel::Deformable;
    if (rc.block_model == BlockModelChoice::Auto) {
      const double E = scene.materials.at(static_cast<size_t>(b.material)).youngs_modulus;
      if (E * block_box_size(b.shape) >= kAutoRigidStiffness * penalty) m = BlockModel::Rigid;
    }
    out.push_back(m);
  }
  return out;
}

Mat3 rotation_matrix(const Vec3& r) {
  const double th = r.norm();
  if (th == 0) return Mat3::Identity();
  const Vec3 k = r / th;
  Mat3 K;
  K << 0, -k.z(), k.y(), k.z(), 0, -k.x(), -k.y(), k.x(), 0;
  return Mat3::Identity() + std::sin(th) * K + (1 - std::cos(th)) * K * K;
}

Vec3 rotation_vector(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Mat3 strain_tensor(const Vec12& D) {
  Mat3 e;
  e << D(6), D(11) / 2, D(10) / 2,
       D(11) / 2, D(7), D(9) / 2,
       D(10) / 2, D(9) / 2, D(8);
  return e;
}

namespace {
// The step map with R = rotation_matrix(D's rotation) given.
StepMap step_map(const Vec3& centroid, const Vec12& D, const Mat3& R) {
  StepMap m;
  m.centroid = centroid;
  m.translation = D.head<3>();
  m.linear = R * (Mat3::Identity() + strain_tensor(D));
  return m;
}
}  // namespace

StepMap step_map(const Vec3& centroid, const Vec12& D) {
  return step_map(centroid, D, rotation_matrix(D.segment<3>(3)));
}

void apply_increment(BlockState& b, const Vec12& D) {
  if (b.model == BlockModel::Fixed) {
    b.last_step.setZero();
    return;
  }
  if (b.model == BlockModel::Rigid) {  // D's strains are 0: x_new = x_c + u_c + R (x - x_c)
    const Mat3 R = rotation_matrix(D.segment<3>(3));
    const Vec3 c = b.mass.centroid, u = D.head<3>();
    for (Vec3& v : b.shape.vertices) v = c + u + R * (v - c);
    b.mass.centroid = c + u;
    b.mass.second_moments = R * b.mass.second_moments * R.transpose();
    b.rotation = R * b.rotation;
    b.last_step = D;
    return;
  }
  const Mat3 R = rotation_matrix(D.segment<3>(3));  // once: the step map's and the accumulated rotation's
  const StepMap m = step_map(b.mass.centroid, D, R);
  for (Vec3& v : b.shape.vertices) v = m.apply(v);
  const double volume0 = b.mass.volume;
  b.mass = mass_properties(b.shape);
  // Mass is conserved: a block whose volume changes with its strain changes its density.
  if (b.mass.volume > 0) b.density *= volume0 / b.mass.volume;
  b.rotation = R * b.rotation;
  b.stress += b.elasticity * D.segment<6>(6);
  b.last_step = D;
}

}  // namespace dda

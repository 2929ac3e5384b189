#pragma once
// Contacts between a landslide block i and another block j (or the fixed terrain).
// ContactGeometry is per-step scratch from the narrow phase; ContactRecord is the persistent
// record that survives from step to step (state, shear history), as in Box2D's contact/sim split.
#include <array>
#include <cstdint>
#include <vector>

#include "geom/polyhedron.h"

namespace dda {

constexpr int kTerrain = -1;  // block index of the OBT in contacts

enum class ContactType : std::uint8_t { VertexFace, EdgeEdge, VertexEdge, VertexVertex };
enum class ContactState : std::uint8_t { Open, Locked, Sliding };

/// Feature id: a vertex {v, -1}, an edge {a, b} with a < b, or a face {f, -1} with is_face set.
struct Feature {
  int a = -1, b = -1;
  bool is_face = false;
  bool operator==(const Feature& o) const { return a == o.a && b == o.b && is_face == o.is_face; }
};

/// One basic contact found by the narrow phase at the start of a step
/// (contact-detection.md section 0: d0 = n . (x_i - x_j), n from j towards i).
struct ContactGeometry {
  ContactType type = ContactType::VertexFace;
  int block_i = 0;          // landslide block
  int block_j = kTerrain;   // other landslide block (index > block_i) or kTerrain
  bool plane_owner_i = false;  // true when i owns the entrance plane (roles swapped)
  Feature feature_i, feature_j;  // features of i and j taking part
  Vec3 point_i = Vec3::Zero();   // contact point on i
  Vec3 point_j = Vec3::Zero();   // contact point on j (foot point / closest point)
  Vec3 normal = Vec3::UnitZ();   // n_ji, unit
  double d0 = 0;                 // signed distance, negative = penetrating
  double area = 0;               // tributary area for cohesion (0 for isolated points)
  double ctl = 0;                // the contact tolerance it was found with (the pair's, m)
  /// Deeper than 5 % of CTL and not confirmed by the geometry (the point is not inside the other
  /// block, another face is the shallower way in, or an E-E crossing lies nearer an edge end than
  /// its depth). The record matcher keeps such a contact only when it continues a record of the
  /// same features: a contact tracked from its first touch may go deep; one that appears deep
  /// from nothing is a misclassified corner (docs/departures.md).
  bool doubtful = false;
};

/// What a contact carries from one accepted step to the next (contact-detection.md section 7):
/// the Mohr-Coulomb state it ended the step in and the springs' history. The per-step geometry
/// comes from detection (ContactGeometry); the per-try state of the open-close loop is apart
/// (sim/contact_law.h ContactTrial), so a redone try never sees a half-updated history.
struct ContactHistory {
  ContactState state = ContactState::Open;  // at the end of the last accepted step
  bool has_slid = false;              // cohesion lost once slid
  /// Elastic elongation of the shear spring (m), in the tangent plane: the shear force is k_s
  /// times it. Kept while sliding, where it sits on the friction cone (|k_s shear| = mu N), so a
  /// contact that stops slipping locks again with the force it carried (sim/contact_law.h).
  Vec3 shear = Vec3::Zero();
  double normal_force = 0;            // N at the end of the last step (compression positive, N)
  /// Normal spring stiffness of this contact (N/m); 0 = the run's penalty p. Chosen when the
  /// contact closes and kept while it stays closed (sim/step.h choose_contact_stiffness).
  double stiffness = 0;
  /// How deep (m, >= 0) the contact already was when it was found with no record before it; its
  /// normal spring is at rest there (ContactRecord::geom.d0 is offset by it). Detection sees every
  /// contact that can close within a step while it is still open (CTL >= 2.5 x the step limit),
  /// so one that appears deep has had its approach missed (a terrain peak within a flat-treated
  /// kink entering under a block's face); a spring starting at that depth would create
  /// 1/2 p d^2 of energy (19 kJ for 1.4 mm at 2e10 N/m). The offset only shrinks, to the depth the
  /// geometry still has (contact/records.h, docs/departures.md).
  double found_depth = 0;
};

/// A persistent contact: this step's geometry and the history matched to it by its key
/// (type, owner, features; contact/records.h).
struct ContactRecord {
  ContactGeometry geom;
  ContactHistory history;
};

}  // namespace dda

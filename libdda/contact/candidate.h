#pragma once
// A contact of one block pair on its way from the feature tests to the output of the narrow phase.
#include "contact/contact.h"

namespace dda {

struct Candidate {
  ContactGeometry g;  // in the pair's frame, as it will be emitted (V-F: the cluster's lowest face id)
  // The feature test's own view, for the depth judgement: whether block i owned the vertex (or
  // the first edge), the features it tested (V-F: the face whose plane gave d0; edges by their
  // topology ids) and an E-E crossing's distance from the nearest edge end.
  bool a_is_i = true;
  int feature_a = -1, feature_b = -1;
  double end_margin = 0;
  // The features named independently of the face order (primitives.h canonical_feature; a V-F by
  // the face whose plane gave d0): the reduction sees the candidates in this order.
  Feature order_i, order_j;
  int cluster = -1;      // V-F: cluster of the plane face (one V-F per vertex and cluster)
  bool dropped = false;  // by the reduction (contact-detection.md 5)
};

}  // namespace dda

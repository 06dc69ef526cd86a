// SPDX-License-Identifier: BSD-3-Clause
#include "bitemesh/index/box_tree.hpp"

#include <boost/geometry.hpp>
#include <boost/geometry/index/rtree.hpp>

#include <iterator>

namespace bitemesh::index {
namespace bg = boost::geometry;
namespace bgi = boost::geometry::index;

using Point = bg::model::point<double, 2, bg::cs::cartesian>;
using GBox = bg::model::box<Point>;

namespace {
GBox to_gbox(const Box& b) { return GBox(Point(b.lo[0], b.lo[1]), Point(b.hi[0], b.hi[1])); }

// An output iterator that fills a span and counts everything offered to it.
struct BoundedOutput {
  using iterator_category = std::output_iterator_tag;
  using value_type = void;
  using difference_type = std::ptrdiff_t;
  using pointer = void;
  using reference = void;
  std::span<std::uint32_t> out;
  std::size_t* count;
  BoundedOutput& operator*() { return *this; }
  BoundedOutput& operator++() { return *this; }
  BoundedOutput operator++(int) { return *this; }
  BoundedOutput& operator=(std::uint32_t id) {
    if (*count < out.size()) out[*count] = id;
    ++*count;
    return *this;
  }
};
}  // namespace

struct BoxTree::Impl {
  // The indexable getter: an id's box is boxes[id]. The tree holds only ids.
  struct Getter {
    using result_type = const GBox&;
    const std::vector<GBox>* boxes;
    result_type operator()(std::uint32_t id) const { return (*boxes)[id]; }
  };
  using Tree = bgi::rtree<std::uint32_t, bgi::linear<16>, Getter>;

  std::vector<GBox> boxes;
  std::vector<bool> present;
  Tree tree;

  Impl() : tree(bgi::linear<16>(), Getter{&boxes}) {}
};

BoxTree::BoxTree() : impl_(std::make_unique<Impl>()) {}

BoxTree::BoxTree(std::span<const Box> boxes) : impl_(std::make_unique<Impl>()) {
  impl_->boxes.reserve(boxes.size());
  for (const Box& b : boxes) impl_->boxes.push_back(to_gbox(b));
  impl_->present.assign(boxes.size(), true);
  std::vector<std::uint32_t> ids(boxes.size());
  for (std::uint32_t i = 0; i < ids.size(); ++i) ids[i] = i;
  // The range constructor uses the packing (STR-like) algorithm.
  impl_->tree = Impl::Tree(ids.begin(), ids.end(), bgi::linear<16>(), Impl::Getter{&impl_->boxes});
}

BoxTree::~BoxTree() = default;
BoxTree::BoxTree(BoxTree&&) noexcept = default;
BoxTree& BoxTree::operator=(BoxTree&&) noexcept = default;

void BoxTree::insert(std::uint32_t id, const Box& box) {
  if (id >= impl_->boxes.size()) {
    // Growing the array would invalidate nothing the tree holds (it stores ids), but the getter
    // must keep pointing at the same vector object, which it does.
    impl_->boxes.resize(id + 1);
    impl_->present.resize(id + 1, false);
  }
  if (impl_->present[id]) remove(id);
  impl_->boxes[id] = to_gbox(box);
  impl_->present[id] = true;
  impl_->tree.insert(id);
}

bool BoxTree::remove(std::uint32_t id) {
  if (id >= impl_->present.size() || !impl_->present[id]) return false;
  impl_->tree.remove(id);
  impl_->present[id] = false;
  return true;
}

std::size_t BoxTree::size() const { return impl_->tree.size(); }

void BoxTree::query_point(double x, double y, std::vector<std::uint32_t>& out) const {
  impl_->tree.query(bgi::covers(Point(x, y)), std::back_inserter(out));
}

void BoxTree::query_box(const Box& box, std::vector<std::uint32_t>& out) const {
  impl_->tree.query(bgi::intersects(to_gbox(box)), std::back_inserter(out));
}

void BoxTree::query_nearest(double x, double y, unsigned k, std::vector<std::uint32_t>& out) const {
  impl_->tree.query(bgi::nearest(Point(x, y), k), std::back_inserter(out));
}

std::size_t BoxTree::query_point(double x, double y, std::span<std::uint32_t> out) const {
  std::size_t n = 0;
  impl_->tree.query(bgi::covers(Point(x, y)), BoundedOutput{out, &n});
  return n;
}

std::size_t BoxTree::query_nearest(double x, double y, std::span<std::uint32_t> out) const {
  std::size_t n = 0;
  impl_->tree.query(bgi::nearest(Point(x, y), static_cast<unsigned>(out.size())), BoundedOutput{out, &n});
  return n;
}

}  // namespace bitemesh::index

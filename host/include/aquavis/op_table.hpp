// How op families reach a backend: each backend fills one OpTable with a maker per family (its
// registration file, host/src/<backend>/*_ops.cpp, expands the list in host/src/ops/families.hpp), and
// make_op checks a family's creation spec once, then calls the maker of the device's backend.
#pragma once
#include <memory>
#include <string>
#include <typeindex>
#include <typeinfo>
#include <unordered_map>

#include "aquavis/device.hpp"
#include "aquavis/error.hpp"

namespace aquavis {

// A family `Op` declares `struct Spec` (what its factory takes), `static constexpr const char* family`
// (its name in messages) and `static void check(const Spec&)` (throws Error(invalid_argument)).
class OpTable {
 public:
  template <class Op>
  using Maker = std::unique_ptr<Op> (*)(Device& device, const typename Op::Spec& spec);

  template <class Op>
  void add(Maker<Op> maker) {
    makers_[std::type_index(typeid(Op))] = reinterpret_cast<void (*)()>(maker);
  }
  template <class Op>
  Maker<Op> find() const {
    const auto it = makers_.find(std::type_index(typeid(Op)));
    return it == makers_.end() ? nullptr : reinterpret_cast<Maker<Op>>(it->second);
  }

 private:
  std::unordered_map<std::type_index, void (*)()> makers_;  // each cast back to its family's Maker
};

// Makes an op of family Op on `device`. Throws Error(invalid_argument) for a bad spec and
// Error(backend_unavailable) when the device's backend does not implement the family.
template <class Op>
std::unique_ptr<Op> make_op(Device& device, const typename Op::Spec& spec) {
  Op::check(spec);
  Device& backend = device.backend_device();
  const auto maker = backend.op_table().template find<Op>();
  if (!maker)
    throw Error(ErrorKind::backend_unavailable, std::string("the ") + std::string(to_string(backend.info().backend)) +
                                                    " backend has no " + Op::family + " op");
  return maker(backend, spec);
}

}  // namespace aquavis

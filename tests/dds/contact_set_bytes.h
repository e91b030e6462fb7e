#pragma once
/// @file
/// A ContactSet as another application writes it (protobuf bytes of vtp.v1.ContactSet):
/// `contacts` contacts of 0.5 N each (the first `first_force_n`), header origin_ns and
/// stamp_ns `origin_ns` (0: not set), source "other_app.contacts".

#include <cstdint>
#include <string>

#include "vtp/tactile.pb.h"

namespace vtp::io::testing {

inline std::string ContactSetBytes(int contacts, std::int64_t origin_ns,
                                   double first_force_n = 0.5) {
  v1::ContactSet m;
  m.mutable_header()->set_seq(1);
  m.mutable_header()->set_stamp_ns(origin_ns);
  m.mutable_header()->set_origin_ns(origin_ns);
  m.mutable_header()->set_source("other_app.contacts");
  for (int i = 0; i < contacts; ++i) {
    v1::ContactSet::Contact* c = m.add_contacts();
    c->set_id(i);
    c->set_force_n(i == 0 ? first_force_n : 0.5);
    c->set_taxels(4);
  }
  return m.SerializeAsString();
}

}  // namespace vtp::io::testing

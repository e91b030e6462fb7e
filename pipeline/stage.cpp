#include "pipeline/stage.h"

namespace vtp {

void Stage::RequestProcess() {
  // Store, then NotifyIfWaiting's fence and read of the waiters: the executor's
  // PrepareWait, then GroupHasWork's read of the flag (EventCount's protocol).
  process_requested_.store(true, std::memory_order_seq_cst);
  if (EventCount* wake = wake_.load(std::memory_order_acquire)) wake->NotifyIfWaiting();
}

InputPortBase::InputPortBase(Stage& owner, std::string_view name, std::type_index type,
                             std::string_view type_name, InputMode mode, bool optional)
    : PortBase(owner, name, type, type_name), mode_(mode), optional_(optional) {
  owner.inputs_.push_back(this);
}

OutputPortBase::OutputPortBase(Stage& owner, std::string_view name, std::type_index type,
                               std::string_view type_name)
    : PortBase(owner, name, type, type_name) {
  owner.outputs_.push_back(this);
}

std::unique_ptr<EdgeBase> ConnectPorts(OutputPortBase& out, InputPortBase& in, std::size_t capacity,
                                       Overflow overflow) {
  VTP_CHECK(out.type() == in.type());
  VTP_CHECK(in.edge_ == nullptr);
  std::unique_ptr<EdgeBase> edge = out.MakeEdge(
      out.owner().name() + "." + out.name() + "->" + in.owner().name() + "." + in.name(), capacity,
      overflow);
  edge->producer = &out.owner();
  edge->consumer = &in.owner();
  out.edges_.push_back(edge.get());
  in.edge_ = edge.get();
  return edge;
}

std::string_view OverflowName(Overflow overflow) {
  switch (overflow) {
    case Overflow::kBlock:
      return "block";
    case Overflow::kDropOldest:
      return "drop_oldest";
    case Overflow::kDropNewest:
      return "drop_newest";
  }
  return "?";
}

}  // namespace vtp

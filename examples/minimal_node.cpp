// The README's "write a new node" example: publishes a walking provision at a configured rate.
#include "felis/node/node.h"
#include "felis/v1/locomotion.pb.h"

using namespace felis;

class ProvisionTalker : public node::Node {
 public:
  static node::ParamSchema parameters(std::string name) {
    node::ParamSchema s(std::move(name));
    s.add_double("rate_hz", 20.0, node::Range::closed(1, 200), "Hz", "Publishing rate");
    s.add_double("speed_stimulus", 0.5, node::Range::closed(0, 2), "", "S_STIM sent (Eq. 3.15)");
    return s;
  }
  explicit ProvisionTalker(node::NodeOptions o) : Node(std::move(o), parameters(o.name)) {}

 protected:
  node::CallbackResult on_configure() override {
    pub_ = create_publisher<v1::WalkingProvision>(registry::topic::kWalkingProvision);
    const auto period = std::chrono::duration<double>(1.0 / params().get_double("rate_hz"));
    provision_.set_speed_stimulus(params().get_double("speed_stimulus"));
    create_timer("provision", std::chrono::duration_cast<node::Duration>(period),
                 [this](const node::TimerTick& tick) {
                   provision_.mutable_header()->set_stamp_ns(tick.scheduled.count());  // on the grid
                   pub_->publish(provision_, ipc::Stamp::kKeep);
                 });
    return node::CallbackResult::kSuccess;
  }

 private:
  std::unique_ptr<Publisher<v1::WalkingProvision>> pub_;
  v1::WalkingProvision provision_;
};

int main(int argc, char** argv) {
  return node::run_node<ProvisionTalker>(argc, argv, "provision_talker", "Publishes a walking provision");
}

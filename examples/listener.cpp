// Listens to the walking provision and reports its rate: the other half of the minimal stack.
#include "felis/node/node.h"
#include "felis/v1/locomotion.pb.h"

using namespace felis;

class ProvisionListener : public node::Node {
 public:
  static node::ParamSchema parameters(std::string name) {
    node::ParamSchema s(std::move(name));
    s.add_double("report_period_s", 2.0, node::Range::closed(0.1, 60), "s", "How often the count is logged");
    return s;
  }
  explicit ProvisionListener(node::NodeOptions o) : Node(std::move(o), parameters(o.name)) {}

 protected:
  node::CallbackResult on_configure() override {
    sub_ = create_subscription<v1::WalkingProvision>(registry::topic::kWalkingProvision,
                                                     [this](const v1::WalkingProvision& p) {
                                                       ++received_;
                                                       last_stimulus_ = p.speed_stimulus();
                                                     });
    const auto period = std::chrono::duration<double>(params().get_double("report_period_s"));
    create_timer("report", std::chrono::duration_cast<node::Duration>(period), [this](const node::TimerTick&) {
      log().info("received {} walking provisions (last S_STIM {:.2f})", received_, last_stimulus_);
    });
    return node::CallbackResult::kSuccess;
  }

 private:
  std::unique_ptr<ipc::Subscriber<v1::WalkingProvision>> sub_;
  std::uint64_t received_ = 0;
  double last_stimulus_ = 0;
};

int main(int argc, char** argv) {
  return node::run_node<ProvisionListener>(argc, argv, "provision_listener", "Counts walking provisions");
}

#include "graph/graph.hpp"

#include <algorithm>
#include <functional>
#include <queue>
#include <set>
#include <sstream>

#include "manifest/manifest.hpp"

namespace rsoi::framework {

std::vector<std::size_t> FindCycle(std::size_t nodes, const std::vector<GraphEdge>& edges) {
  std::vector<std::vector<const GraphEdge*>> out(nodes);
  for (const auto& e : edges) out[e.from].push_back(&e);
  enum class Mark { kNew, kOnStack, kDone };
  std::vector<Mark> mark(nodes, Mark::kNew);
  std::vector<const GraphEdge*> stack;
  std::vector<std::size_t> cycle;
  std::function<bool(std::size_t)> visit = [&](std::size_t n) {
    mark[n] = Mark::kOnStack;
    for (const GraphEdge* e : out[n]) {
      stack.push_back(e);
      if (mark[e->to] == Mark::kOnStack) {
        auto start = std::find_if(stack.begin(), stack.end(), [&](const GraphEdge* s) { return s->from == e->to; });
        for (auto it = start; it != stack.end(); ++it) cycle.push_back((*it)->id);
        return true;
      }
      if (mark[e->to] == Mark::kNew && visit(e->to)) return true;
      stack.pop_back();
    }
    mark[n] = Mark::kDone;
    return false;
  };
  for (std::size_t n = 0; n < nodes; ++n) {
    if (mark[n] == Mark::kNew && visit(n)) return cycle;
  }
  return {};
}

std::vector<std::size_t> TopologicalOrder(std::size_t nodes, const std::vector<GraphEdge>& edges) {
  std::vector<std::size_t> indegree(nodes, 0);
  std::vector<std::vector<std::size_t>> out(nodes);
  for (const auto& e : edges) {
    out[e.from].push_back(e.to);
    ++indegree[e.to];
  }
  std::priority_queue<std::size_t, std::vector<std::size_t>, std::greater<>> ready;
  for (std::size_t n = 0; n < nodes; ++n) {
    if (indegree[n] == 0) ready.push(n);
  }
  std::vector<std::size_t> order;
  std::vector<bool> placed(nodes, false);
  while (!ready.empty()) {
    const std::size_t n = ready.top();
    ready.pop();
    order.push_back(n);
    placed[n] = true;
    for (std::size_t m : out[n]) {
      if (--indegree[m] == 0) ready.push(m);
    }
  }
  for (std::size_t n = 0; n < nodes; ++n) {
    if (!placed[n]) order.push_back(n);
  }
  return order;
}

namespace {
std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '"' || c == '{' || c == '}' || c == '|' || c == '<' || c == '>' || c == '\\') out += '\\';
    out += c;
  }
  return out;
}
std::string ShortType(const std::string& full) {
  const auto dot = full.rfind('.');
  return dot == std::string::npos ? full : full.substr(dot + 1);
}
}  // namespace

std::string ToDot(const ValidatedDeployment& d) {
  std::ostringstream dot;
  const Manifest& m = d.manifest;
  dot << "digraph \"" << Escape(m.name) << "\" {\n"
      << "  rankdir=LR;\n  node [shape=record, fontname=\"Helvetica\", fontsize=10];\n"
      << "  edge [fontname=\"Helvetica\", fontsize=9];\n";
  auto record = [&](const std::string& id, const PluginInfo& info, const std::string& extra) {
    std::string ins;
    std::string outs;
    for (const auto& p : info.ports) {
      std::string& side = p.direction == PortDirection::kInput ? ins : outs;
      if (!side.empty()) side += "|";
      side += "<" + p.name + ">" + Escape(p.name) + "\\n" + Escape(ShortType(p.type));
    }
    dot << "  \"" << id << "\" [label=\"{{" << ins << "}|" << Escape(id) << "\\n(" << Escape(info.name) << ")" << extra
        << "|{" << outs << "}}\"];\n";
  };
  bool runtime_used = false;
  for (const auto& c : m.connections) {
    runtime_used = runtime_used || c.from.instance == kRuntimeInstanceId || c.to.instance == kRuntimeInstanceId;
  }
  for (std::size_t i = 0; i < m.instances.size(); ++i) {
    const auto& inst = m.instances[i];
    const auto& t = d.trigger_of[i];
    std::ostringstream extra;
    if (t.kind == TriggerSpec::Kind::kPeriodic) extra << "\\n" << t.rate_hz << " Hz";
    if (t.kind == TriggerSpec::Kind::kOnInput) extra << "\\non " << t.port;
    if (!inst.process.empty()) extra << "\\nprocess " << inst.process;
    if (inst.critical) extra << "\\ncritical";
    record(inst.id, *d.plugin_of[i], extra.str());
  }
  if (runtime_used) record(std::string(kRuntimeInstanceId), RuntimePluginInfo(), "");
  for (const auto& c : m.connections) {
    const InstanceDecl* from = m.FindInstance(c.from.instance);
    const PluginInfo* info = from ? d.plugin_of[from->index] : &RuntimePluginInfo();
    const PortInfo* port = info->FindPort(c.from.port);
    std::string label = port ? ShortType(port->type) : "";
    if (c.policy == Policy::kQueue) label += "\\nqueue " + std::to_string(c.depth);
    if (c.transport == Transport::kDds) label += "\\ndds " + c.topic;
    if (c.max_age_s > 0) label += "\\nmax_age " + std::to_string(c.max_age_s) + " s";
    dot << "  \"" << c.from.instance << "\":" << c.from.port << " -> \"" << c.to.instance << "\":" << c.to.port
        << " [label=\"" << label << "\"" << (c.delay ? ", style=dashed, taillabel=\"z^-1\"" : "")
        << (c.transport == Transport::kDds ? ", color=blue" : "") << "];\n";
  }
  // ROS 2 topics: one node per topic, an edge from each publishing port and to each subscribing one.
  std::set<std::string> topics;
  for (const auto& e : m.ros2) {
    const std::string node = "ros2:" + e.RosName();
    if (topics.insert(node).second) {
      dot << "  \"" << Escape(node) << "\" [shape=box, style=rounded, color=darkgreen, label=\"ROS 2\\n"
          << Escape(e.RosName()) << "\"];\n";
    }
    const InstanceDecl* inst = m.FindInstance(e.port.instance);
    const PortInfo* port = inst ? d.plugin_of[inst->index]->FindPort(e.port.port) : nullptr;
    if (port == nullptr) continue;
    const std::string qos = e.qos_given_as_object ? "explicit QoS" : e.qos_profile;
    const std::string label = ShortType(port->type) + "\\n" + qos;
    if (port->direction == PortDirection::kOutput) {
      dot << "  \"" << e.port.instance << "\":" << e.port.port << " -> \"" << Escape(node) << "\" [label=\"" << label
          << "\", color=darkgreen];\n";
    } else {
      dot << "  \"" << Escape(node) << "\" -> \"" << e.port.instance << "\":" << e.port.port << " [label=\"" << label
          << "\", color=darkgreen];\n";
    }
  }
  dot << "}\n";
  return dot.str();
}

}  // namespace rsoi::framework

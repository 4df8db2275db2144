// baleka._core.pclink: the firmware's PC link codec (baleka/firmware/pc_link.hpp) for
// baleka.pclink: command packets from keyword fields, telemetry packets decoded raw and in SI,
// and the stream parser a PC reads telemetry with.
#include <cstdio>
#include <string>

#include "baleka/bus/crc.hpp"
#include "baleka/firmware/pc_link.hpp"
#include "baleka/serve/telemetry_log.hpp"
#include "bindings.hpp"

namespace baleka_py {

namespace {

using namespace baleka;
namespace pl = baleka::pclink;

// The eleven floats by name, in packet order (the one list Python sees).
struct GainField {
  const char* name;
  float GainSet::*member;
};
constexpr GainField kGainFields[] = {
    {"r_cmd", &GainSet::r_cmd}, {"s_cmd", &GainSet::s_cmd}, {"k_r", &GainSet::k_r},
    {"k_s", &GainSet::k_s},     {"ki_r", &GainSet::ki_r},   {"ki_s", &GainSet::ki_s},
    {"ks_r", &GainSet::ks_r},   {"kd_r", &GainSet::kd_r},   {"ks_s", &GainSet::ks_s},
    {"kd_s", &GainSet::kd_s},   {"k_i", &GainSet::k_i}};

py::dict gains_dict(const GainSet& g) {
  py::dict d;
  for (const GainField& f : kGainFields) d[f.name] = static_cast<double>(g.*f.member);
  return d;
}

GainSet gains_from(const py::object& o) {
  GainSet g;
  if (o.is_none()) return g;
  const py::dict d = o.cast<py::dict>();
  for (auto kv : d) {
    const std::string k = kv.first.cast<std::string>();
    bool found = false;
    for (const GainField& f : kGainFields)
      if (k == f.name) {
        g.*f.member = kv.second.cast<float>();
        found = true;
      }
    if (!found) throw py::key_error("gains: no gain named '" + k + "' (r_cmd, s_cmd, k_r, ...)");
  }
  return g;
}

std::string bytes_of(const py::bytes& b) {
  return b;
}

// A telemetry packet for Python: raw, and in SI.
struct PyTelemetry {
  pl::Telemetry raw;
  pl::TelemetrySI si;
  std::uint64_t lost_before = 0;  // packets lost on the link just before it (parser's gap)
};

py::object telemetry_or_none(const std::string& b) {
  if (b.size() != pl::kTelemetryBytes)
    throw py::value_error("a telemetry packet is " + std::to_string(pl::kTelemetryBytes) +
                          " bytes, not " + std::to_string(b.size()));
  PyTelemetry t;
  if (!pl::decode_telemetry(reinterpret_cast<const std::uint8_t*>(b.data()), &t.raw))
    return py::none();
  t.si = pl::to_si(t.raw);
  return py::cast(t);
}

}  // namespace

void bind_pclink(py::module_& parent) {
  py::module_ m = parent.def_submodule(
      "pclink", "The firmware's PC link: packets, CRC-16/CCITT-FALSE, telemetry in SI.");
  m.attr("BAUD") = pl::kBaud;
  m.attr("TELEMETRY_BYTES") = pl::kTelemetryBytes;
  m.attr("COMMAND_BYTES") = pl::kCommandBytes;
  py::dict ops;
  const std::pair<const char*, int> op_names[] = {{"KILL_BRIDGE", pl::kKillBridge},
                                                  {"WRITE_ENABLE", pl::kWriteEnable},
                                                  {"BRIDGE_ENABLE", pl::kBridgeEnable},
                                                  {"ZERO_POSITION", pl::kZeroPosition},
                                                  {"GAIN_SET", pl::kGainSet},
                                                  {"GAIN_CHANGE_M1", pl::kGainChangeM1},
                                                  {"GAIN_CHANGE_M2", pl::kGainChangeM2},
                                                  {"CONFIG_SET", pl::kConfigSet},
                                                  {"CURRENT_COMMAND", pl::kCurrentCommand},
                                                  {"POSITION_COMMAND", pl::kPositionCommand},
                                                  {"START_CONTROL", pl::kStartControl},
                                                  {"TRIGGER_ONESHOT", pl::kTriggerOneshot}};
  for (const auto& [n, v] : op_names) {
    m.attr(n) = v;
    ops[n] = v;
  }
  m.attr("OPS") = ops;
  m.attr("STATUS_GAIN_SET") = pl::kStatusGainSet;
  m.attr("STATUS_CONFIG") = pl::kStatusConfig;
  m.attr("STATUS_START") = pl::kStatusStart;
  m.attr("GAIN_DEFAULTS") = gains_dict(GainSet{});

  m.def(
      "crc16_ccitt_false",
      [](const py::bytes& b) {
        const std::string s = bytes_of(b);
        return crc16_ccitt_false(reinterpret_cast<const std::uint8_t*>(s.data()), s.size());
      },
      py::arg("data"), "CRC-16/CCITT-FALSE (poly 0x1021, init 0xFFFF): the PC link's CRC.");
  m.def(
      "encode_command",
      [](int op, const py::object& gains, std::int32_t m1c, std::int32_t m2c, std::int32_t m1p,
         std::int32_t m2p, int status, int trigger) {
        if (op < 0 || op > 255 || status < 0 || status > 255 || trigger < 0 || trigger > 255)
          throw py::value_error("encode_command: op, status and trigger are bytes (0 to 255)");
        pl::Command c;
        c.op = static_cast<std::uint8_t>(op);
        c.gains = gains_from(gains);
        c.m1c = m1c;
        c.m2c = m2c;
        c.m1p = m1p;
        c.m2p = m2p;
        c.status = static_cast<std::uint8_t>(status);
        c.trigger = static_cast<std::uint8_t>(trigger);
        const pl::CommandBytes b = pl::encode(c);
        return py::bytes(reinterpret_cast<const char*>(b.data()), b.size());
      },
      py::arg("op"), py::arg("gains") = py::none(), py::arg("m1c") = 0, py::arg("m2c") = 0,
      py::arg("m1p") = 0, py::arg("m2p") = 0, py::arg("status") = 0, py::arg("trigger") = 0,
      "A 69-byte command packet. gains: a dict of the eleven floats by name (the missing ones "
      "take the firmware's defaults, GAIN_DEFAULTS).");
  m.def(
      "decode_command",
      [](const py::bytes& b) {
        const std::string s = bytes_of(b);
        if (s.size() != pl::kCommandBytes) throw py::value_error("a command packet is 69 bytes");
        const auto* p = reinterpret_cast<const std::uint8_t*>(s.data());
        const pl::Command c = pl::decode_command(p);
        py::dict d;
        d["op"] = c.op;
        d["m1c"] = c.m1c;
        d["m2c"] = c.m2c;
        d["m1p"] = c.m1p;
        d["m2p"] = c.m2p;
        d["gains"] = gains_dict(c.gains);
        d["status"] = c.status;
        d["trigger"] = c.trigger;
        d["crc_ok"] = pl::carried_crc(p, s.size()) == pl::body_crc(p, s.size());
        return d;
      },
      py::arg("packet"), "A command packet's fields (and whether its CRC is good).");
  m.def(
      "encode_telemetry",
      [](std::array<std::int16_t, 2> cur, std::array<std::int32_t, 2> counts,
         std::array<std::int32_t, 2> vel, std::array<float, 8> log, int status) {
        pl::Telemetry t;
        for (std::size_t k = 0; k < 2; ++k) t.motor[k] = {cur[k], counts[k], vel[k]};
        t.log = log;
        t.status = static_cast<std::uint8_t>(status);
        const pl::TelemetryBytes b = pl::encode(t);
        return py::bytes(reinterpret_cast<const char*>(b.data()), b.size());
      },
      py::arg("current_dc1"), py::arg("counts"), py::arg("velocity_ds1"), py::arg("log"),
      py::arg("status"), "A 59-byte telemetry packet (what the firmware sends).");
  m.def(
      "decode_telemetry", [](const py::bytes& b) { return telemetry_or_none(bytes_of(b)); },
      py::arg("packet"), "A 59-byte telemetry packet decoded, or None if its START or CRC is bad.");

  py::class_<PyTelemetry>(m, "Telemetry",
                          "One telemetry packet: the raw drive data and log, and the same in SI "
                          "(the firmware's conversions). Its data are one cycle old.")
      .def_property_readonly("current_dc1",
                             [](const PyTelemetry& t) {
                               return std::array<std::int16_t, 2>{t.raw.motor[0].current_dc1,
                                                                  t.raw.motor[1].current_dc1};
                             })
      .def_property_readonly(
          "counts",
          [](const PyTelemetry& t) {
            return std::array<std::int32_t, 2>{t.raw.motor[0].counts, t.raw.motor[1].counts};
          })
      .def_property_readonly("velocity_ds1",
                             [](const PyTelemetry& t) {
                               return std::array<std::int32_t, 2>{t.raw.motor[0].velocity_ds1,
                                                                  t.raw.motor[1].velocity_ds1};
                             })
      .def_property_readonly(
          "log", [](const PyTelemetry& t) { return t.raw.log; },
          "the controller's eight log floats, in slot order")
      .def_property_readonly("status", [](const PyTelemetry& t) { return t.raw.status; })
      .def_property_readonly(
          "lost_before", [](const PyTelemetry& t) { return t.lost_before; },
          "packets lost on the link just before this one (a parser's count; 0 otherwise)")
      .def_property_readonly(
          "phi", [](const PyTelemetry& t) { return t.si.phi; }, "rad")
      .def_property_readonly(
          "phi_dot", [](const PyTelemetry& t) { return t.si.dphi; }, "rad/s")
      .def_property_readonly(
          "current_a", [](const PyTelemetry& t) { return t.si.current_a; },
          "A, the drives' readings")
      .def_property_readonly(
          "i_cmd_a", [](const PyTelemetry& t) { return t.si.i_cmd_a; },
          "A, the controller's commands")
      .def_property_readonly(
          "f_r", [](const PyTelemetry& t) { return t.si.f_r; }, "N")
      .def_property_readonly(
          "f_s", [](const PyTelemetry& t) { return t.si.f_s; }, "N")
      .def_property_readonly(
          "r", [](const PyTelemetry& t) { return t.si.r; }, "m")
      .def_property_readonly(
          "s", [](const PyTelemetry& t) { return t.si.s; }, "m")
      .def_property_readonly("e_r", [](const PyTelemetry& t) { return t.si.e_r; })
      .def_property_readonly("e_s", [](const PyTelemetry& t) { return t.si.e_s; })
      .def(
          "motor_valid", [](const PyTelemetry& t, int motor) { return t.si.motor_valid(motor); },
          py::arg("motor"), "all three replies of motor 0 or 1 valid since the last packet")
      .def("__repr__", [](const PyTelemetry& t) {
        char b[96];
        std::snprintf(b, sizeof(b), "<Telemetry r=%.4f m f_r=%.3f N status=0x%02X>", t.si.r,
                      t.si.f_r, t.raw.status);
        return std::string(b);
      });

  py::class_<pl::TelemetryParser>(m, "TelemetryParser",
                                  "Finds telemetry packets in a byte stream (garbage skipped).")
      .def(py::init<>())
      .def(
          "feed",
          [](pl::TelemetryParser& p, const py::bytes& b) {
            const std::string s = bytes_of(b);
            py::list out;
            p.feed(reinterpret_cast<const std::uint8_t*>(s.data()), s.size(),
                   [&](const pl::Telemetry& t) {
                     PyTelemetry pt{t, pl::to_si(t), p.last_gap()};
                     out.append(py::cast(pt));
                   });
            return out;
          },
          py::arg("data"), "The good packets these bytes completed, in order.")
      .def_property_readonly("packets",
                             [](const pl::TelemetryParser& p) { return p.counters().packets; })
      .def_property_readonly("crc_errors",
                             [](const pl::TelemetryParser& p) { return p.counters().crc_errors; })
      .def_property_readonly(
          "bytes_skipped", [](const pl::TelemetryParser& p) { return p.counters().bytes_skipped; })
      .def_property_readonly(
          "packets_lost", [](const pl::TelemetryParser& p) { return p.counters().packets_lost; },
          "packets lost between good ones (the bytes skipped between them, in whole packets)");

  // The one log format (baleka/serve/telemetry_log.hpp), as `baleka log` writes it.
  py::class_<TelemetryLog>(m, "TelemetryLog",
                           "The robot's telemetry written as a recording a fit reads: a CSV row "
                           "a packet in trajectory.csv's column names (t at 5 ms a packet, phi1, "
                           "phi2, ...; docs/pc_link.md). The file must not exist.")
      .def(py::init<const std::string&, const std::string&, int>(), py::arg("path"),
           py::arg("source") = "python", py::arg("from_motion") = 0,
           "from_motion: time 0 at the first packet in which a motor has turned that many "
           "encoder counts (earlier rows at negative times).")
      .def(
          "add", [](TelemetryLog& l, const PyTelemetry& t) { l.add(t.raw, t.lost_before); },
          py::arg("packet"),
          "Write (or, before the motion, hold) one packet's row; the packets its parser lost "
          "just before it keep their 5 ms in t.")
      .def("close", &TelemetryLog::close, "Write what is held and close the file.")
      .def("__enter__", [](TelemetryLog& l) -> TelemetryLog& { return l; })
      .def("__exit__", [](TelemetryLog& l, py::args) { l.close(); })
      .def_property_readonly("packets", &TelemetryLog::packets)
      .def_property_readonly("lost", &TelemetryLog::lost, "packets lost between the rows")
      .def_property_readonly("last_time_s", &TelemetryLog::last_time_s,
                             "s; nan while time 0 waits for the motion")
      .def_property_readonly("moved", &TelemetryLog::moved)
      .def_property_readonly(
          "held", [](const TelemetryLog& l) { return std::make_pair(l.held().r, l.held().theta); },
          "(r m, theta rad) where the first packet had the leg")
      .def_property_readonly("path", &TelemetryLog::path);
}

}  // namespace baleka_py

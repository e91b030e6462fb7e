// dds_security_bench PKI_DIR [SAMPLES]: what DDS Security costs on the DDS path. Two
// participants of one process (identities pub and sub of a `vtpipe security init
// PKI_DIR --participants pub,sub` PKI), UDP over loopback, intraprocess delivery off, a
// best-effort writer sending SAMPLES (default 2000) samples at 1 kHz; once without and
// once with security (the PKI's governance: payload and submessages AES-GCM encrypted),
// for a small (256 B, a contact set) and a large (16 KiB, a 64x64 frame) payload. Prints
// per case: time from creating the participants to the writer matching the reader
// (discovery, plus authentication handshake when secure), one-way latency p50/p99 and the
// process CPU time per sample (both sides). Numbers in docs/security.md.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "dds/bytes_reader.h"
#include "dds/bytes_writer.h"
#include "dds/participant.h"
#include "dds/qos_profile.h"
#include "dds/security.h"

namespace {

using Clock = std::chrono::steady_clock;

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec) * 1e-6;
}

double Percentile(std::vector<std::int64_t> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const auto index = static_cast<std::size_t>(p * static_cast<double>(values.size() - 1));
  return static_cast<double>(values[index]) * 1e-3;  // us
}

void RunCase(const std::string& pki, bool secure, std::size_t bytes, int samples, int domain) {
  vtp::dds::ParticipantOptions writer_options{.domain_id = domain,
                                              .transport = vtp::dds::Transport::kUdp};
  vtp::dds::ParticipantOptions reader_options = writer_options;
  if (secure) {
    writer_options.security = vtp::dds::SecurityConfigInDir(pki, "pub");
    reader_options.security = vtp::dds::SecurityConfigInDir(pki, "sub");
  }
  std::vector<std::int64_t> latency_ns(static_cast<std::size_t>(samples));
  std::atomic<int> received{0};
  const auto created = Clock::now();
  vtp::dds::Participant writer_participant(writer_options);
  vtp::dds::Participant reader_participant(reader_options);
  const vtp::dds::QosProfile qos = vtp::dds::QosProfileByName("sensor", 64);
  const std::string topic = "vtp/bench/security";
  vtp::dds::BytesReader reader(
      reader_participant, topic, "vtp::Bench", qos,
      [&](std::span<const std::uint8_t> payload, const vtp::dds::SampleMeta&) {
        std::int64_t sent = 0;
        if (payload.size() < sizeof sent) return;
        std::memcpy(&sent, payload.data(), sizeof sent);
        const int i = received.fetch_add(1);
        if (i < samples) latency_ns[static_cast<std::size_t>(i)] = NowNs() - sent;
      });
  vtp::dds::BytesWriter writer(writer_participant, topic, "vtp::Bench", qos);
  if (!writer.WaitForReaders(1, std::chrono::seconds(20))) {
    std::printf("%-7s %6zu B: no match within 20 s\n", secure ? "secure" : "plain", bytes);
    return;
  }
  const double match_ms = std::chrono::duration<double, std::milli>(Clock::now() - created).count();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // let key exchange settle
  std::vector<std::uint8_t> payload(bytes, 0x5a);
  const double cpu_before = CpuSeconds();
  auto next = Clock::now();
  for (int i = 0; i < samples; ++i) {
    next += std::chrono::milliseconds(1);
    std::this_thread::sleep_until(next);
    const std::int64_t now = NowNs();
    std::memcpy(payload.data(), &now, sizeof now);
    writer.Write(payload);
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const double cpu_us = (CpuSeconds() - cpu_before) * 1e6 / samples;
  const int got = std::min(received.load(), samples);
  latency_ns.resize(static_cast<std::size_t>(got));
  std::printf(
      "%-7s %6zu B: match %7.1f ms  received %5d/%d  latency p50 %7.1f us  p99 %7.1f us"
      "  cpu %6.1f us/sample\n",
      secure ? "secure" : "plain", bytes, match_ms, got, samples, Percentile(latency_ns, 0.5),
      Percentile(latency_ns, 0.99), cpu_us);
  std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: dds_security_bench PKI_DIR [SAMPLES]\n");
    return 2;
  }
  const std::string pki = argv[1];
  const int samples = argc > 2 ? std::max(10, std::atoi(argv[2])) : 2000;
  vtp::dds::SetIntraprocessDelivery(false);
  const int domain = 150 + static_cast<int>(getpid() % 40);
  for (std::size_t bytes : {std::size_t{256}, std::size_t{16384}}) {
    for (bool secure : {false, true}) RunCase(pki, secure, bytes, samples, domain);
  }
  return 0;
}

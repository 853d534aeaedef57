// SPDX-License-Identifier: MIT
// The generated ROS 2 types on the wire: their DDS type names are the ones rmw_cyclonedds uses,
// and the bytes Cyclone writes for them are the ones an independent little-endian XCDR1 encoder
// (below, written from the ROS message definitions and the CDR rules, not from the generated
// code) produces, and Cyclone reads such bytes back into the same values. The bytes are
// captured from a real writer: written on a loopback-only participant (tests/dds/loopback.hpp),
// delivered locally to a reader on the same participant and taken raw with dds_takecdr.
#include <doctest/doctest.h>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsrt/log.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "hal_dds/ros_types.hpp"
#include "loopback.hpp"

namespace {

using Bytes = std::vector<std::uint8_t>;

// ---------------------------------------------------------------------------------------------
// The independent encoder: plain CDR (XCDR1), little endian. A 4-byte encapsulation header
// (CDR_LE = 00 01, options 00 00), then each member in declaration order, each primitive aligned
// to its own size (8 for double) counted from the first byte after the header; a string is a
// uint32 length that counts the terminating NUL, the bytes, the NUL; a sequence a uint32 count
// then the elements; a fixed array just its elements; a struct its members (no padding of its
// own beyond its members' alignment). At the end (XTypes 1.3, 7.6.3.1.2, which Cyclone
// implements) the payload is padded with zeros to a multiple of 4 and the two low bits of the
// options' second byte say how many bytes that added: 00 01 00 00 for the common case of a
// payload that ends aligned, 00 01 00 0n otherwise. RTPS receivers (rmw_cyclonedds, Fast DDS)
// do not interpret the options; Cyclone's reader accepts the unpadded form too.
class CdrLe {
public:
    CdrLe() : bytes_{0x00, 0x01, 0x00, 0x00} {}

    void octet(std::uint8_t v) { bytes_.push_back(v); }
    void u32(std::uint32_t v) {
        align(4);
        for (int i = 0; i < 4; ++i) bytes_.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
    }
    void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
    void f32(float v) {
        std::uint32_t bits = 0;
        std::memcpy(&bits, &v, sizeof bits);
        u32(bits);
    }
    void f64(double v) {
        std::uint64_t bits = 0;
        std::memcpy(&bits, &v, sizeof bits);
        align(8);
        for (int i = 0; i < 8; ++i) bytes_.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
    }
    void str(std::string_view s) {
        u32(static_cast<std::uint32_t>(s.size() + 1));
        for (const char c : s) bytes_.push_back(static_cast<std::uint8_t>(c));
        bytes_.push_back(0);
    }
    void count(std::size_t n) { u32(static_cast<std::uint32_t>(n)); }

    /// The sample as a writer emits it: padded to 4, the padding in the options.
    [[nodiscard]] Bytes bytes() const {
        Bytes b = bytes_;
        const std::size_t pad = (4 - payloadSize() % 4) % 4;
        b.insert(b.end(), pad, 0);
        b[3] = static_cast<std::uint8_t>(pad);
        return b;
    }
    /// Without the end padding, options 00 00: as a writer that ignores XTypes' option bits would.
    [[nodiscard]] const Bytes& unpadded() const { return bytes_; }
    [[nodiscard]] std::size_t payloadSize() const { return bytes_.size() - 4; }

private:
    void align(std::size_t n) {
        while (payloadSize() % n != 0) bytes_.push_back(0);
    }
    Bytes bytes_;
};

// The ROS messages, member by member, as their .msg files define them.
void encTime(CdrLe& e, std::int32_t sec, std::uint32_t nanosec) {
    e.i32(sec);
    e.u32(nanosec);
}
void encHeader(CdrLe& e, std::int32_t sec, std::uint32_t nanosec, std::string_view frame) {
    encTime(e, sec, nanosec);
    e.str(frame);
}
void encVec3(CdrLe& e, double x, double y, double z) {
    e.f64(x);
    e.f64(y);
    e.f64(z);
}

// ---------------------------------------------------------------------------------------------
// Cyclone's side: a topic of one type on the loopback participant, with a reliable keep-all
// reader and writer; the writer's sample is delivered to the reader in process.
class Wire {
public:
    Wire(const dds_test::LoopbackDomain& d, const dds_topic_descriptor_t& desc, std::string_view base,
         bool explicitXcdr1 = false)
        : desc_(desc) {
        dds_qos_t* qos = dds_create_qos();
        dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
        dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
        if (explicitXcdr1) {
            const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
            dds_qset_data_representation(qos, 1, &xcdr1);
        }
        topic_ = dds_create_topic(d.participant(), &desc, dds_test::uniqueTopicName(base).c_str(), qos, nullptr);
        reader_ = dds_create_reader(d.participant(), topic_, qos, nullptr);
        writer_ = dds_create_writer(d.participant(), topic_, qos, nullptr);
        dds_delete_qos(qos);
    }
    ~Wire() {
        if (type_ != nullptr) ddsi_serdata_unref(typeHolder_);
        for (const dds_entity_t e : {writer_, reader_, topic_}) {
            if (e > 0) (void)dds_delete(e);
        }
    }
    Wire(const Wire&) = delete;
    Wire& operator=(const Wire&) = delete;

    [[nodiscard]] bool ok() const { return topic_ > 0 && reader_ > 0 && writer_ > 0; }
    [[nodiscard]] dds_entity_t topic() const { return topic_; }

    /// Writes the sample and returns the serialized form the reader got (header included);
    /// empty if nothing arrived within 5 s.
    Bytes writeAndCapture(const void* sample) {
        if (dds_write(writer_, sample) != DDS_RETCODE_OK) return {};
        struct ddsi_serdata* sd = nullptr;
        dds_sample_info_t info;
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
        while (dds_takecdr(reader_, &sd, 1, &info, 0) != 1) {
            if (std::chrono::steady_clock::now() > deadline) return {};
            std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        Bytes out(ddsi_serdata_size(sd));
        ddsi_serdata_to_ser(sd, 0, out.size(), out.data());
        if (type_ == nullptr) {  // keep the reader's sertype for parse()
            type_ = sd->type;
            typeHolder_ = sd;
        } else {
            ddsi_serdata_unref(sd);
        }
        return info.valid_data ? out : Bytes{};
    }

    /// Reads bytes (header included) as the reader's type would off the network into *sample
    /// (zero-initialised by the caller; free its contents with dds_sample_free). False if
    /// Cyclone rejects them. Needs a writeAndCapture first (for the type).
    bool parse(const Bytes& bytes, void* sample) {
        if (type_ == nullptr) return false;
        ddsrt_iovec_t iov;
        iov.iov_base = const_cast<std::uint8_t*>(bytes.data());
        iov.iov_len = static_cast<ddsrt_iov_len_t>(bytes.size());
        struct ddsi_serdata* sd = ddsi_serdata_from_ser_iov(type_, SDK_DATA, 1, &iov, bytes.size());
        if (sd == nullptr) return false;
        const bool ok = ddsi_serdata_to_sample(sd, sample, nullptr, nullptr);
        ddsi_serdata_unref(sd);
        return ok;
    }

    void freeContents(void* sample) const { dds_sample_free(sample, &desc_, DDS_FREE_CONTENTS); }

private:
    const dds_topic_descriptor_t& desc_;
    dds_entity_t topic_ = 0;
    dds_entity_t reader_ = 0;
    dds_entity_t writer_ = 0;
    const struct ddsi_sertype* type_ = nullptr;
    struct ddsi_serdata* typeHolder_ = nullptr;  // keeps type_ referenced
};

std::string hex(const Bytes& b) {
    std::string s;
    char buf[4];
    for (std::size_t i = 0; i < b.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%02x", b[i]);
        s += buf;
        s += (i % 16 == 15) ? '\n' : ' ';
    }
    return s;
}

// Warnings and errors Cyclone logs while a test runs (its default sink is stderr).
struct LogCapture {
    int problems = 0;
    std::string text;
    LogCapture() { dds_set_log_sink(&LogCapture::sink, this); }
    ~LogCapture() { dds_set_log_sink(nullptr, nullptr); }
    LogCapture(const LogCapture&) = delete;
    LogCapture& operator=(const LogCapture&) = delete;
    static void sink(void* self, const dds_log_data_t* d) {
        auto* c = static_cast<LogCapture*>(self);
        if ((d->priority & (DDS_LC_FATAL | DDS_LC_ERROR | DDS_LC_WARNING)) != 0) {
            ++c->problems;
            c->text.append(d->message, d->size);
        }
    }
};

char* cstr(std::string& s) { return s.data(); }

}  // namespace

TEST_CASE("every generated descriptor carries the ROS 2 type name rmw_cyclonedds uses") {
    struct Row {
        const dds_topic_descriptor_t* desc;
        std::string_view constant;
        const char* ros;  // written out here, independently of ros_types.hpp
    };
    namespace tn = hal::dds::type_name;
    const Row rows[] = {
        {&builtin_interfaces_msg_dds__Time__desc, tn::kTime, "builtin_interfaces::msg::dds_::Time_"},
        {&std_msgs_msg_dds__Header__desc, tn::kHeader, "std_msgs::msg::dds_::Header_"},
        {&std_msgs_msg_dds__Float32__desc, tn::kFloat32, "std_msgs::msg::dds_::Float32_"},
        {&geometry_msgs_msg_dds__Vector3__desc, tn::kVector3, "geometry_msgs::msg::dds_::Vector3_"},
        {&geometry_msgs_msg_dds__Twist__desc, tn::kTwist, "geometry_msgs::msg::dds_::Twist_"},
        {&geometry_msgs_msg_dds__TwistStamped__desc, tn::kTwistStamped, "geometry_msgs::msg::dds_::TwistStamped_"},
        {&geometry_msgs_msg_dds__Point__desc, tn::kPoint, "geometry_msgs::msg::dds_::Point_"},
        {&geometry_msgs_msg_dds__Quaternion__desc, tn::kQuaternion, "geometry_msgs::msg::dds_::Quaternion_"},
        {&geometry_msgs_msg_dds__Pose__desc, tn::kPose, "geometry_msgs::msg::dds_::Pose_"},
        {&geometry_msgs_msg_dds__PoseWithCovariance__desc, tn::kPoseWithCovariance,
         "geometry_msgs::msg::dds_::PoseWithCovariance_"},
        {&geometry_msgs_msg_dds__TwistWithCovariance__desc, tn::kTwistWithCovariance,
         "geometry_msgs::msg::dds_::TwistWithCovariance_"},
        {&nav_msgs_msg_dds__Odometry__desc, tn::kOdometry, "nav_msgs::msg::dds_::Odometry_"},
        {&sensor_msgs_msg_dds__LaserScan__desc, tn::kLaserScan, "sensor_msgs::msg::dds_::LaserScan_"},
        {&diagnostic_msgs_msg_dds__KeyValue__desc, tn::kKeyValue, "diagnostic_msgs::msg::dds_::KeyValue_"},
        {&diagnostic_msgs_msg_dds__DiagnosticStatus__desc, tn::kDiagnosticStatus,
         "diagnostic_msgs::msg::dds_::DiagnosticStatus_"},
        {&diagnostic_msgs_msg_dds__DiagnosticArray__desc, tn::kDiagnosticArray,
         "diagnostic_msgs::msg::dds_::DiagnosticArray_"},
    };
    for (const Row& r : rows) {
        CAPTURE(r.ros);
        CHECK(std::string_view(r.desc->m_typename) == r.ros);
        CHECK(r.constant == r.ros);
        // No key: ROS 2 topics are keyless (one instance per topic).
        CHECK(r.desc->m_nkeys == 0u);
    }
    CHECK(hal::dds::kRosTopicPrefix == "rt/");
}

TEST_CASE("the loopback domain starts, and a topic carries its type name, without a warning") {
    LogCapture log;
    {
        dds_test::LoopbackDomain d;
        REQUIRE(d.ok());
        Wire w(d, geometry_msgs_msg_dds__Twist__desc, "startup");
        REQUIRE(w.ok());
        char name[128] = {};
        REQUIRE(dds_get_type_name(w.topic(), name, sizeof name) >= 0);
        CHECK(std::string_view(name) == "geometry_msgs::msg::dds_::Twist_");
        char topicName[128] = {};
        REQUIRE(dds_get_name(w.topic(), topicName, sizeof topicName) >= 0);
        CHECK(std::string_view(topicName).substr(0, 3) == "rt/");
    }
    CAPTURE(log.text);
    CHECK(log.problems == 0);
}

TEST_CASE("Twist: 4-byte CDR_LE header and six doubles, as the writer emits and the reader accepts") {
    dds_test::LoopbackDomain d;
    REQUIRE(d.ok());
    for (const bool explicitXcdr1 : {false, true}) {
        CAPTURE(explicitXcdr1);  // default QoS and XCDR1 asked for: the same bytes
        Wire w(d, geometry_msgs_msg_dds__Twist__desc, explicitXcdr1 ? "twist_xcdr1" : "twist");
        REQUIRE(w.ok());
        geometry_msgs_msg_dds__Twist_ t{};
        t.linear = {1.5, -2.25, 3.0};
        t.angular = {0.125, -0.5, 1.0e-3};
        CdrLe e;
        encVec3(e, 1.5, -2.25, 3.0);
        encVec3(e, 0.125, -0.5, 1.0e-3);
        const Bytes got = w.writeAndCapture(&t);
        CAPTURE(hex(got));
        CHECK(got.size() == 4 + 48);
        CHECK(got == e.bytes());

        geometry_msgs_msg_dds__Twist_ back{};
        REQUIRE(w.parse(e.bytes(), &back));
        CHECK(back.linear.x == 1.5);
        CHECK(back.linear.y == -2.25);
        CHECK(back.linear.z == 3.0);
        CHECK(back.angular.x == 0.125);
        CHECK(back.angular.y == -0.5);
        CHECK(back.angular.z == 1.0e-3);
    }
}

TEST_CASE("TwistStamped: a Header (stamp, frame id, padded to 8) and the Twist's six doubles") {
    dds_test::LoopbackDomain d;
    REQUIRE(d.ok());
    for (const char* frame : {"base_link", "b", ""}) {
        CAPTURE(frame);
        Wire w(d, geometry_msgs_msg_dds__TwistStamped__desc, "twist_stamped");
        REQUIRE(w.ok());
        geometry_msgs_msg_dds__TwistStamped_ t{};
        std::string f = frame;
        t.header.stamp = {1700000000, 123456789u};
        t.header.frame_id = f.data();
        t.twist.linear = {0.75, 0.0, 0.0};
        t.twist.angular = {0.0, 0.0, -0.3};
        CdrLe e;
        encHeader(e, 1700000000, 123456789u, frame);
        encVec3(e, 0.75, 0.0, 0.0);  // aligned to 8 after the string
        encVec3(e, 0.0, 0.0, -0.3);
        const Bytes got = w.writeAndCapture(&t);
        CAPTURE(hex(got));
        CHECK(got == e.bytes());
        geometry_msgs_msg_dds__TwistStamped_ back{};
        REQUIRE(w.parse(e.bytes(), &back));
        CHECK(back.twist.linear.x == 0.75);
        CHECK(back.twist.angular.z == -0.3);
        CHECK(std::string(back.header.frame_id) == frame);
        dds_sample_free(&back, &geometry_msgs_msg_dds__TwistStamped__desc, DDS_FREE_CONTENTS);
    }
}

TEST_CASE("Float32: one float after the header") {
    dds_test::LoopbackDomain d;
    REQUIRE(d.ok());
    Wire w(d, std_msgs_msg_dds__Float32__desc, "float32");
    REQUIRE(w.ok());
    std_msgs_msg_dds__Float32_ f{};
    f.data = -0.7f;
    CdrLe e;
    e.f32(-0.7f);
    const Bytes got = w.writeAndCapture(&f);
    CAPTURE(hex(got));
    CHECK(got.size() == 8);
    CHECK(got == e.bytes());
    std_msgs_msg_dds__Float32_ back{};
    REQUIRE(w.parse(e.bytes(), &back));
    CHECK(back.data == -0.7f);
}

namespace {

struct OdomValues {
    std::int32_t sec;
    std::uint32_t nanosec;
    std::string frame;
    std::string child;
    double pos[3];
    double quat[4];  // x y z w
    double twist[6];
    double covBase;  // covariance[i] = covBase + i (pose), -(covBase + i) (twist)
};

void fill(OdomValues& v, nav_msgs_msg_dds__Odometry_& m) {
    m.header.stamp = {v.sec, v.nanosec};
    m.header.frame_id = cstr(v.frame);
    m.child_frame_id = cstr(v.child);
    m.pose.pose.position = {v.pos[0], v.pos[1], v.pos[2]};
    m.pose.pose.orientation = {v.quat[0], v.quat[1], v.quat[2], v.quat[3]};
    m.twist.twist.linear = {v.twist[0], v.twist[1], v.twist[2]};
    m.twist.twist.angular = {v.twist[3], v.twist[4], v.twist[5]};
    for (int i = 0; i < 36; ++i) {
        m.pose.covariance[i] = v.covBase + i;
        m.twist.covariance[i] = -(v.covBase + i);
    }
}

Bytes encode(const OdomValues& v) {
    CdrLe e;
    encHeader(e, v.sec, v.nanosec, v.frame);
    e.str(v.child);
    // pose: PoseWithCovariance { Pose { Point, Quaternion }, float64[36] }
    for (const double p : v.pos) e.f64(p);
    for (const double q : v.quat) e.f64(q);
    for (int i = 0; i < 36; ++i) e.f64(v.covBase + i);
    // twist: TwistWithCovariance { Twist { linear, angular }, float64[36] }
    for (const double t : v.twist) e.f64(t);
    for (int i = 0; i < 36; ++i) e.f64(-(v.covBase + i));
    return e.bytes();
}

}  // namespace

TEST_CASE("Odometry: strings of odd lengths pad the doubles to 8, covariances as 36 doubles each") {
    dds_test::LoopbackDomain d;
    REQUIRE(d.ok());
    Wire w(d, nav_msgs_msg_dds__Odometry__desc, "odom");
    REQUIRE(w.ok());
    // "odom" (5 with its NUL) ends at payload 17, child_frame_id's length goes at 20;
    // "base_footprint" (15) ends at 39, so position.x is padded to 40. The empty frames (1 byte
    // each) pad 13 -> 16 and 17 -> 24.
    OdomValues cases[] = {
        {1700000000,
         123456789u,
         "odom",
         "base_footprint",
         {1.25, -3.5, 0.0},
         {0.0, 0.0, 0.3826834323650898, 0.9238795325112867},
         {0.4, 0.0, 0.0, 0.0, 0.0, -0.2},
         0.5},
        {-2, 300000000u, "", "", {-1.0e5, 2.0e-3, 7.0}, {0.1, -0.2, 0.3, 0.9}, {-1.0, 2.0, 3.0, 4.0, 5.0, 6.0}, -100.0},
        {0, 0u, "map_frame_12", "b", {0, 0, 0}, {0, 0, 0, 1}, {0, 0, 0, 0, 0, 0}, 0.0},
    };
    for (OdomValues& v : cases) {
        CAPTURE(v.frame);
        CAPTURE(v.child);
        nav_msgs_msg_dds__Odometry_ m{};
        fill(v, m);
        const Bytes want = encode(v);
        const Bytes got = w.writeAndCapture(&m);
        CAPTURE(hex(got));
        CHECK(got.size() == want.size());
        CHECK(got == want);

        nav_msgs_msg_dds__Odometry_ back{};
        REQUIRE(w.parse(want, &back));
        CHECK(back.header.stamp.sec == v.sec);
        CHECK(back.header.stamp.nanosec == v.nanosec);
        CHECK(std::string_view(back.header.frame_id) == v.frame);
        CHECK(std::string_view(back.child_frame_id) == v.child);
        CHECK(back.pose.pose.position.x == v.pos[0]);
        CHECK(back.pose.pose.orientation.w == v.quat[3]);
        CHECK(back.pose.covariance[35] == v.covBase + 35);
        CHECK(back.twist.twist.angular.z == v.twist[5]);
        CHECK(back.twist.covariance[0] == -v.covBase);
        w.freeContents(&back);
    }
}

TEST_CASE("LaserScan: seven floats then two float sequences, special values bit for bit") {
    dds_test::LoopbackDomain d;
    REQUIRE(d.ok());
    Wire w(d, sensor_msgs_msg_dds__LaserScan__desc, "scan");
    REQUIRE(w.ok());
    const float inf = std::numeric_limits<float>::infinity();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::vector<float> ranges = {0.5f, inf, 3.25f, nan, -inf};
    std::vector<float> intensities = {10.0f, 0.0f, 7.5f};
    std::string frame = "laser";
    sensor_msgs_msg_dds__LaserScan_ s{};
    s.header.stamp = {42, 999999999u};
    s.header.frame_id = cstr(frame);
    s.angle_min = -1.5f;
    s.angle_max = 1.5f;
    s.angle_increment = 0.75f;
    s.time_increment = 1.0e-4f;
    s.scan_time = 0.1f;
    s.range_min = 0.05f;
    s.range_max = 12.0f;
    s.ranges = {static_cast<std::uint32_t>(ranges.size()), static_cast<std::uint32_t>(ranges.size()), ranges.data(),
                false};
    s.intensities = {static_cast<std::uint32_t>(intensities.size()), static_cast<std::uint32_t>(intensities.size()),
                     intensities.data(), false};

    CdrLe e;
    encHeader(e, 42, 999999999u, "laser");
    for (const float f : {-1.5f, 1.5f, 0.75f, 1.0e-4f, 0.1f, 0.05f, 12.0f}) e.f32(f);
    e.count(ranges.size());
    for (const float r : ranges) e.f32(r);
    e.count(intensities.size());
    for (const float i : intensities) e.f32(i);

    const Bytes got = w.writeAndCapture(&s);
    CAPTURE(hex(got));
    CHECK(got == e.bytes());

    sensor_msgs_msg_dds__LaserScan_ back{};
    REQUIRE(w.parse(e.bytes(), &back));
    CHECK(back.range_max == 12.0f);
    REQUIRE(back.ranges._length == 5u);
    CHECK(back.ranges._buffer[2] == 3.25f);
    CHECK(std::isnan(back.ranges._buffer[3]));
    CHECK(back.ranges._buffer[4] == -inf);
    REQUIRE(back.intensities._length == 3u);
    CHECK(back.intensities._buffer[2] == 7.5f);
    w.freeContents(&back);

    // An empty scan: both counts zero.
    s.ranges = {0, 0, nullptr, false};
    s.intensities = {0, 0, nullptr, false};
    CdrLe empty;
    encHeader(empty, 42, 999999999u, "laser");
    for (const float f : {-1.5f, 1.5f, 0.75f, 1.0e-4f, 0.1f, 0.05f, 12.0f}) empty.f32(f);
    empty.count(0);
    empty.count(0);
    CHECK(w.writeAndCapture(&s) == empty.bytes());
}

TEST_CASE("DiagnosticArray: two statuses, byte levels and key/values between strings") {
    dds_test::LoopbackDomain d;
    REQUIRE(d.ok());
    Wire w(d, diagnostic_msgs_msg_dds__DiagnosticArray__desc, "diagnostics");
    REQUIRE(w.ok());
    std::string frame = "";
    std::string n0 = "earshot: filter", m0 = "ok", h0 = "earshot-node";
    std::string n1 = "earshot: scan", m1 = "stale scan", h1 = "";
    std::string k0 = "qp_iterations", v0 = "7", k1 = "interventions", v1 = "1234", k2 = "age_ms", v2 = "250.5";
    diagnostic_msgs_msg_dds__KeyValue_ kv0[] = {{cstr(k0), cstr(v0)}, {cstr(k1), cstr(v1)}};
    diagnostic_msgs_msg_dds__KeyValue_ kv1[] = {{cstr(k2), cstr(v2)}};
    diagnostic_msgs_msg_dds__DiagnosticStatus_ st[2] = {};
    st[0].level = hal::dds::diagnostic_level::kOk;
    st[0].name = cstr(n0);
    st[0].message = cstr(m0);
    st[0].hardware_id = cstr(h0);
    st[0].values = {2, 2, kv0, false};
    st[1].level = hal::dds::diagnostic_level::kStale;
    st[1].name = cstr(n1);
    st[1].message = cstr(m1);
    st[1].hardware_id = cstr(h1);
    st[1].values = {1, 1, kv1, false};
    diagnostic_msgs_msg_dds__DiagnosticArray_ a{};
    a.header.stamp = {1700000001, 5u};
    a.header.frame_id = cstr(frame);
    a.status = {2, 2, st, false};

    CdrLe e;
    encHeader(e, 1700000001, 5u, "");
    e.count(2);
    e.octet(0);  // level, then name's length aligned to 4
    e.str(n0);
    e.str(m0);
    e.str(h0);
    e.count(2);
    e.str(k0);
    e.str(v0);
    e.str(k1);
    e.str(v1);
    e.octet(3);
    e.str(n1);
    e.str(m1);
    e.str(h1);
    e.count(1);
    e.str(k2);
    e.str(v2);

    const Bytes got = w.writeAndCapture(&a);
    CAPTURE(hex(got));
    CAPTURE(hex(e.bytes()));
    CHECK(got == e.bytes());

    // The payload ends in "250.5\0" two bytes short of a multiple of 4: padded, options 00 02.
    CHECK(e.bytes()[3] == 2);
    CHECK(e.bytes().size() == e.unpadded().size() + 2);

    for (const bool padded : {true, false}) {
        CAPTURE(padded);
        diagnostic_msgs_msg_dds__DiagnosticArray_ back{};
        REQUIRE(w.parse(padded ? e.bytes() : e.unpadded(), &back));
        REQUIRE(back.status._length == 2u);
        CHECK(back.status._buffer[1].level == 3);
        CHECK(std::string_view(back.status._buffer[0].hardware_id) == h0);
        CHECK(std::string_view(back.status._buffer[1].hardware_id).empty());
        REQUIRE(back.status._buffer[0].values._length == 2u);
        CHECK(std::string_view(back.status._buffer[0].values._buffer[1].value) == "1234");
        CHECK(std::string_view(back.status._buffer[1].values._buffer[0].key) == "age_ms");
        CHECK(std::string_view(back.status._buffer[1].values._buffer[0].value) == "250.5");
        w.freeContents(&back);
    }
}

TEST_CASE("malformed bytes off the wire are rejected, not read past") {
    dds_test::LoopbackDomain d;
    REQUIRE(d.ok());
    Wire w(d, diagnostic_msgs_msg_dds__KeyValue__desc, "keyvalue");
    REQUIRE(w.ok());
    std::string k = "key", v = "value";
    diagnostic_msgs_msg_dds__KeyValue_ kv{cstr(k), cstr(v)};
    CdrLe e;
    e.str(k);
    e.str(v);
    const Bytes good = e.bytes();
    REQUIRE(w.writeAndCapture(&kv) == good);

    diagnostic_msgs_msg_dds__KeyValue_ back{};
    REQUIRE(w.parse(good, &back));
    CHECK(std::string_view(back.value) == "value");
    w.freeContents(&back);

    Bytes truncated(good.begin(), good.end() - 3);
    diagnostic_msgs_msg_dds__KeyValue_ t{};
    CHECK_FALSE(w.parse(truncated, &t));

    Bytes longString = good;  // the first length claims more bytes than there are
    longString[4] = 0xff;
    diagnostic_msgs_msg_dds__KeyValue_ l{};
    CHECK_FALSE(w.parse(longString, &l));

    Bytes noNul = good;  // "key" without its terminating NUL
    noNul[4 + 4 + 3] = 'x';
    diagnostic_msgs_msg_dds__KeyValue_ n{};
    CHECK_FALSE(w.parse(noNul, &n));
}

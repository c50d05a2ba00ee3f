// Composes the MuJoCo scene of a task and robot: MuJoCo imports the robot's URDF, its MJCF is
// saved and wrapped in a mount body placed at the robot's base, and the table, goal strip,
// objects, camera, light and position actuators are added around it.
#include <mujoco/mujoco.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <string>

#include "hil/sim/arm/scene.h"
#include "hil/sim/arm/world.h"
#include "shared/robot/robot_registry.h"

namespace rapl::arm {
namespace {

// mj_loadXML / mj_saveLastXML share global parser state in MuJoCo 2.2: one at a time.
std::mutex& mujoco_parser_mutex() {
  static std::mutex m;
  return m;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The directory for MuJoCo's model files, or an error naming the variable that points elsewhere
// (the standard library reads TMPDIR, TMP, TEMP and TEMPDIR in that order, else /tmp).
std::filesystem::path temp_directory() {
  std::error_code ec;
  std::filesystem::path dir = std::filesystem::temp_directory_path(ec);
  if (!ec) return dir;
  std::string source = "/tmp";
  for (const char* var : {"TMPDIR", "TMP", "TEMP", "TEMPDIR"}) {
    if (const char* value = std::getenv(var)) {
      source = std::string(var) + "=" + value;
      break;
    }
  }
  throw std::runtime_error("no directory for MuJoCo's model files: " + source +
                           " is not a directory (" + ec.message() + ")");
}

std::filesystem::path temp_file(const char* stem) {
  static std::atomic<int> counter{0};
  return temp_directory() /
         (std::string("rapl-arm-") + stem + "-" + std::to_string(::getpid()) + "-" +
          std::to_string(counter++) + ".xml");
}

std::string fmt(double v) {
  char b[48];
  std::snprintf(b, sizeof b, "%.10g", v);
  return b;
}
std::string fmt3(double x, double y, double z) { return fmt(x) + " " + fmt(y) + " " + fmt(z); }

// MuJoCo's MJCF of the robot's URDF.
std::string robot_mjcf(Robot robot) {
  const robot::RobotDescription& d = robot::FindRobotDescription(std::string(robot_name(robot)));
  const std::string urdf = robot::DefaultRobotsDirectory() + "/" + d.urdf_file;
  std::lock_guard<std::mutex> parser_lock(mujoco_parser_mutex());
  char error[1000] = "";
  mjModel* m = mj_loadXML(urdf.c_str(), nullptr, error, sizeof error);
  if (!m) throw std::runtime_error("MuJoCo cannot load " + urdf + ": " + error);
  const std::filesystem::path out = temp_file("robot");
  const int ok = mj_saveLastXML(out.c_str(), m, error, sizeof error);
  mj_deleteModel(m);
  if (!ok) throw std::runtime_error("MuJoCo cannot save the MJCF of " + urdf + ": " + error);
  std::string text = read_text(out);
  std::filesystem::remove(out);
  return text;
}

std::string replace_once(std::string text, const std::string& what, const std::string& with,
                         bool last = false) {
  const std::size_t at = last ? text.rfind(what) : text.find(what);
  if (at == std::string::npos)
    throw std::runtime_error("unexpected MJCF from MuJoCo's URDF import: no '" + what + "'");
  text.replace(at, what.size(), with);
  return text;
}

}  // namespace

std::string object_rgba(Task task, int i) {
  static const char* kRed = "0.85 0.12 0.10 1";
  static const char* kGreen = "0.15 0.65 0.20 1";
  static const char* kBlue = "0.30 0.55 0.95 1";  // the goal strip's blue, a distractor colour
  if (task == Task::kGroup) return i == 0 ? kRed : kGreen;
  static const char* kClutter[6] = {kRed, kGreen, kBlue, kRed, kGreen, kBlue};
  return kClutter[i];
}

std::string scene_mjcf(Task task, Robot robot) {
  using S = WorldSpec;
  // Camera frame from the viewing direction: x to the image right, y up, looking along -z.
  const Eigen::Vector3d d = Eigen::Vector3d(S::kCameraDirection[0], S::kCameraDirection[1],
                                            S::kCameraDirection[2]).normalized();
  const Eigen::Vector3d z = -d;
  const Eigen::Vector3d x = d.cross(Eigen::Vector3d::UnitZ()).normalized();
  const Eigen::Vector3d y = z.cross(x);

  std::ostringstream world;
  world << "<light name=\"sun\" pos=\"0.6 0 2.5\" dir=\"0 0 -1\" directional=\"true\" "
           "diffuse=\"0.6 0.6 0.6\" specular=\"0.1 0.1 0.1\" castshadow=\"false\"/>\n"
        << "<camera name=\"third_person\" pos=\""
        << fmt3(S::kCameraPosition[0], S::kCameraPosition[1], S::kCameraPosition[2])
        << "\" xyaxes=\"" << fmt3(x.x(), x.y(), x.z()) << " " << fmt3(y.x(), y.y(), y.z())
        << "\" fovy=\"" << fmt(S::kCameraFovyDeg) << "\"/>\n"
        << "<geom name=\"floor\" type=\"plane\" size=\"3 3 0.1\" rgba=\"0.55 0.55 0.58 1\" "
           "group=\"2\"/>\n"
        << "<geom name=\"table\" type=\"box\" size=\""
        << fmt3(S::kTableSizeX / 2, S::kTableSizeY / 2, S::kTableTopZ / 2) << "\" pos=\""
        << fmt3(S::kTableCentreX, S::kTableCentreY, S::kTableTopZ / 2)
        << "\" rgba=\"0.72 0.58 0.42 1\" friction=\"" << fmt(S::kObjectFriction)
        << " 0.005 0.0001\" group=\"2\"/>\n"
        // Visual only: a thin light-blue sheet on the table top.
        << "<geom name=\"goal_strip\" type=\"box\" size=\""
        << fmt3(S::kGoalSizeX / 2, S::kTableSizeY / 2, 0.0005) << "\" pos=\""
        << fmt3(S::kGoalCentreX, S::kTableCentreY, S::kTableTopZ + 0.0005)
        << "\" rgba=\"0.55 0.78 1.0 1\" contype=\"0\" conaffinity=\"0\" group=\"2\"/>\n";
  for (int i = 0; i < object_count(task); ++i) {
    const BoxSize size = object_size(task, i);
    world << "<body name=\"object" << i << "\" pos=\"0 0 " << fmt(1.0 + 0.1 * i) << "\">"
          << "<joint name=\"object" << i << "\" type=\"free\" damping=\"0\"/>"
          << "<geom type=\"box\" size=\"" << fmt3(size[0] / 2, size[1] / 2, size[2] / 2)
          << "\" density=\"" << fmt(S::kObjectDensity) << "\" friction=\""
          << fmt(S::kObjectFriction) << " 0.005 0.0001\" rgba=\"" << object_rgba(task, i)
          << "\" group=\"2\"/></body>\n";
  }
  const std::array<double, 3> base = robot_base(robot);
  // Yawed by pi: the arm's +x (its reach at home) points to the world's -x, over the table.
  world << "<body name=\"robot_mount\" pos=\"" << fmt3(base[0], base[1], base[2])
        << "\" quat=\"0 0 0 1\">\n";

  const robot::RobotModel& model = kinematics(robot);
  std::ostringstream actuators;
  actuators << "<actuator>\n";
  for (int j = 0; j < model.num_joints(); ++j) {
    const robot::Joint& joint = model.joints()[j];
    const double kp = j < 4 ? 1500.0 : 300.0;  // N m / rad
    actuators << "<position name=\"" << joint.name << "\" joint=\"" << joint.name << "\" kp=\""
              << fmt(kp) << "\" ctrllimited=\"true\" ctrlrange=\"" << fmt(joint.limits.lower)
              << " " << fmt(joint.limits.upper) << "\" forcelimited=\"true\" forcerange=\""
              << fmt(-joint.limits.effort) << " " << fmt(joint.limits.effort) << "\"/>\n";
  }
  actuators << "</actuator>\n";

  std::string xml = robot_mjcf(robot);
  xml = replace_once(xml, "<worldbody>",
                     "<option timestep=\"" + fmt(S::kSubstepDt) + "\"/>\n"
                     "<visual><global offwidth=\"" + std::to_string(S::kRenderSize) +
                         "\" offheight=\"" + std::to_string(S::kRenderSize) +
                         "\"/><quality offsamples=\"0\"/>"
                         "<headlight ambient=\"0.35 0.35 0.35\" diffuse=\"0.4 0.4 0.4\"/></visual>\n"
                         "<worldbody>\n" + world.str());
  xml = replace_once(xml, "</worldbody>", "</body>\n</worldbody>", /*last=*/true);
  xml = replace_once(xml, "</mujoco>", actuators.str() + "</mujoco>", /*last=*/true);
  return xml;
}

const mjModel* scene_model(Task task, Robot robot) {
  static std::mutex cache_mutex;
  static std::map<std::pair<Task, Robot>, mjModel*> cache;  // lives as long as the process
  std::lock_guard<std::mutex> cache_lock(cache_mutex);
  auto it = cache.find({task, robot});
  if (it != cache.end()) return it->second;

  const std::string xml = scene_mjcf(task, robot);
  const std::filesystem::path file = temp_file("scene");
  {
    std::ofstream out(file, std::ios::binary);
    out << xml;
    if (!out) throw std::runtime_error("cannot write " + file.string());
  }
  char error[1000] = "";
  mjModel* m = nullptr;
  {
    std::lock_guard<std::mutex> parser_lock(mujoco_parser_mutex());
    m = mj_loadXML(file.c_str(), nullptr, error, sizeof error);
  }
  std::filesystem::remove(file);
  if (!m)
    throw std::runtime_error("MuJoCo cannot compile the arm scene (" +
                             std::string(task_name(task)) + ", " +
                             std::string(robot_name(robot)) + "): " + error);
  // Joint damping and rotor inertia of the arm (the URDFs carry none).
  const robot::RobotModel& model = kinematics(robot);
  for (int j = 0; j < model.num_joints(); ++j) {
    const int id = mj_name2id(m, mjOBJ_JOINT, model.joints()[j].name.c_str());
    if (id < 0) throw std::runtime_error("arm scene has no joint " + model.joints()[j].name);
    const int dof = m->jnt_dofadr[id];
    // N m s / rad; the iiwa's heavier links need more to be well damped.
    if (robot == Robot::kPanda) {
      m->dof_damping[dof] = j < 4 ? 40.0 : 5.0;
    } else {
      m->dof_damping[dof] = j < 4 ? 70.0 : 10.0;
    }
    m->dof_armature[dof] = 0.1;                  // kg m^2
  }
  cache[{task, robot}] = m;
  return m;
}

}  // namespace rapl::arm

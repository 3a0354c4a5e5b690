#include "facecap/face/expressions.h"

#include <map>

#include "facecap/util/error.h"

namespace facecap {
namespace {

struct Expression {
  std::string name;
  // Muscle base names (without _left / _right, applied to both sides) or contraction names.
  std::vector<std::pair<std::string, double>> contractions;
};

// Action units after Ekman and Friesen's FACS as Parke and Waters map them onto the linear
// muscles (Computer Facial Animation, ch. 6).
const std::vector<Expression>& Expressions() {
  static const std::vector<Expression> expressions = {
      {"neutral", {}},
      {"happiness", {{"zygomatic_major", 0.9}, {"mouth_open", 0.08}, {"eyelid", 0.15}}},
      {"surprise",
       {{"frontalis_inner", 0.9},
        {"frontalis_major", 0.9},
        {"frontalis_outer", 0.7},
        {"mouth_open", 0.6}}},
      {"anger",
       {{"lateral_corrugator", 0.9},
        {"frontalis_inner", -0.2},
        {"labii_nasi", 0.4},
        {"angular_depressor", 0.3},
        {"eyelid", 0.1}}},
      {"sadness",
       {{"frontalis_inner", 0.7}, {"lateral_corrugator", 0.4}, {"angular_depressor", 0.8}}},
      {"fear",
       {{"frontalis_inner", 0.8},
        {"frontalis_major", 0.5},
        {"lateral_corrugator", 0.4},
        {"angular_depressor", 0.4},
        {"mouth_open", 0.3}}},
      {"disgust",
       {{"labii_nasi", 0.9},
        {"inner_labii_nasi", 0.8},
        {"lateral_corrugator", 0.4},
        {"angular_depressor", 0.3}}},
      {"mouth_open", {{"mouth_open", 1.0}}},
      {"blink", {{"eyelid", 1.0}}},
  };
  return expressions;
}

}  // namespace

const std::vector<std::string>& ExpressionNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> list;
    for (const Expression& e : Expressions()) list.push_back(e.name);
    return list;
  }();
  return names;
}

Eigen::VectorXd NamedExpression(const MuscleRig& rig, const std::string& name) {
  const std::vector<std::string> columns = ContractionNames(rig);
  std::map<std::string, int> index;
  for (size_t i = 0; i < columns.size(); ++i) index[columns[i]] = static_cast<int>(i);
  for (const Expression& e : Expressions()) {
    if (e.name != name) continue;
    Eigen::VectorXd c = Eigen::VectorXd::Zero(static_cast<int>(columns.size()));
    for (const auto& [muscle, value] : e.contractions) {
      for (const std::string& key : {muscle, muscle + "_left", muscle + "_right"}) {
        const auto found = index.find(key);
        if (found != index.end()) c[found->second] = value;
      }
    }
    return c;
  }
  std::string known;
  for (const std::string& n : ExpressionNames()) known += (known.empty() ? "" : ", ") + n;
  throw BadInput("expression '" + name + "'", "is not a named expression", "use one of " + known);
}

}  // namespace facecap

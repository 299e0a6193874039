// The Tcl command over the movement-file parsers (ns2-mint/replay_parse.*):
//   mint-replay-parse setdest NAME TEXT       -> scenario
//   mint-replay-parse bonnmotion NAME TEXT DIM -> scenario
//   mint-replay-parse params NAME TEXT         -> {field dim}
// NAME names the file in messages; TEXT is its contents. A scenario is the
// dict tcl/mint-replay.tcl runs: field {0.0 0.0 max_x max_y} or {}, nodes
// {index {initial {X x Y y where w} legs {{t x y v where} ...}}}.
#include <string>

#include "ns2-mint/ns/mint_testbed.hpp"
#include "ns2-mint/replay_parse.hpp"

namespace mint::ns2 {

namespace {

Tcl_Obj* text_obj(const std::string& s) { return Tcl_NewStringObj(s.data(), static_cast<int>(s.size())); }

// The file's text; a computed number (no text) as Tcl's expr would print it.
Tcl_Obj* number_obj(const replay::Number& n) { return n.text.empty() ? Tcl_NewDoubleObj(n.value) : text_obj(n.text); }

void put(Tcl_Obj* dict, const char* key, Tcl_Obj* value) {
  Tcl_DictObjPut(nullptr, dict, Tcl_NewStringObj(key, -1), value);
}

Tcl_Obj* field_obj(const std::optional<replay::Field>& field) {
  Tcl_Obj* list = Tcl_NewListObj(0, nullptr);
  if (!field) return list;
  Tcl_Obj* items[] = {Tcl_NewStringObj("0.0", -1), Tcl_NewStringObj("0.0", -1), number_obj(field->x),
                      number_obj(field->y)};
  Tcl_SetListObj(list, 4, items);
  return list;
}

Tcl_Obj* node_obj(const replay::Node& node) {
  Tcl_Obj* dict = Tcl_NewDictObj();
  if (node.initial) {
    Tcl_Obj* initial = Tcl_NewDictObj();
    put(initial, "X", number_obj(node.initial->x));
    put(initial, "Y", number_obj(node.initial->y));
    put(initial, "where", text_obj(node.initial->where));
    put(dict, "initial", initial);
  }
  if (node.has_legs) {
    Tcl_Obj* legs = Tcl_NewListObj(0, nullptr);
    for (const replay::Leg& leg : node.legs) {
      Tcl_Obj* items[] = {number_obj(leg.t), number_obj(leg.x), number_obj(leg.y), number_obj(leg.v),
                          text_obj(leg.where)};
      Tcl_ListObjAppendElement(nullptr, legs, Tcl_NewListObj(5, items));
    }
    put(dict, "legs", legs);
  }
  return dict;
}

Tcl_Obj* scenario_obj(const replay::Scenario& scenario) {
  Tcl_Obj* nodes = Tcl_NewDictObj();
  for (const replay::Node& node : scenario.nodes) Tcl_DictObjPut(nullptr, nodes, text_obj(node.index), node_obj(node));
  Tcl_Obj* dict = Tcl_NewDictObj();
  put(dict, "field", field_obj(scenario.field));
  put(dict, "nodes", nodes);
  return dict;
}

std::string arg(Tcl_Obj* obj) {
  int length = 0;
  const char* bytes = Tcl_GetStringFromObj(obj, &length);
  return std::string(bytes, static_cast<std::size_t>(length));
}

Tcl_Obj* parse(int objc, Tcl_Obj* const objv[]) {
  const std::string what = objc > 1 ? arg(objv[1]) : "";
  if (what == "setdest" && objc == 4) return scenario_obj(replay::parse_setdest(arg(objv[2]), arg(objv[3])));
  if (what == "params" && objc == 4) {
    const replay::Params params = replay::parse_params(arg(objv[2]), arg(objv[3]));
    Tcl_Obj* items[] = {field_obj(params.field), Tcl_NewIntObj(params.dim)};
    return Tcl_NewListObj(2, items);
  }
  if (what == "bonnmotion" && objc == 5) {
    const std::string dim = arg(objv[4]);
    if (dim != "2" && dim != "3") throw replay::ParseError("mint-replay-parse: dim must be 2 or 3, not \"" + dim + "\"");
    return scenario_obj(replay::parse_bonnmotion(arg(objv[2]), arg(objv[3]), dim == "3" ? 3 : 2));
  }
  throw replay::ParseError(
      "mint-replay-parse: wrong # args: should be \"mint-replay-parse setdest NAME TEXT\", "
      "\"mint-replay-parse bonnmotion NAME TEXT DIM\" or \"mint-replay-parse params NAME TEXT\"");
}

int replay_parse_command(ClientData, Tcl_Interp* interp, int objc, Tcl_Obj* const objv[]) {
  IeeeFloatingPoint ieee;  // a file's numbers may overflow (an error, not ns's SIGFPE)
  try {
    Tcl_SetObjResult(interp, parse(objc, objv));
    return TCL_OK;
  } catch (const std::exception& e) {
    Tcl_SetObjResult(interp, Tcl_NewStringObj(e.what(), -1));
    return TCL_ERROR;
  }
}

}  // namespace

void register_replay_parse(Tcl_Interp* interp) {
  Tcl_CreateObjCommand(interp, "mint-replay-parse", replay_parse_command, nullptr, nullptr);
}

}  // namespace mint::ns2

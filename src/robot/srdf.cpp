// The <disable_collisions> pairs of an SRDF, read with TinyXML and mapped to model links.
#include "srdf.hpp"

#include <tinyxml.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "../util/bounded_file.hpp"
#include "armplan/error.hpp"

namespace armplan::detail {

std::vector<std::pair<int, int>> srdfDisabledCollisions(
    const std::string& path, const std::function<std::optional<int>(const std::string&)>& link_of) {
  const std::string text = readBoundedFile(path, "SRDF", kMaxSrdfBytes);
  TiXmlDocument doc;
  doc.Parse(text.c_str(), nullptr, TIXML_ENCODING_UTF8);
  if (doc.Error())
    throw Error(path + ":" + std::to_string(doc.ErrorRow()) + ":" + std::to_string(doc.ErrorCol()) +
                ": not well-formed XML: " + doc.ErrorDesc());
  const TiXmlElement* root = doc.RootElement();
  if (root == nullptr || root->ValueStr() != "robot")
    throw Error(path + ": not an SRDF (the root element must be <robot>)");
  std::vector<std::pair<int, int>> pairs;
  for (const TiXmlElement* e = root->FirstChildElement("disable_collisions"); e != nullptr;
       e = e->NextSiblingElement("disable_collisions")) {
    const std::string at = path + ":" + std::to_string(e->Row()) + ": <disable_collisions>";
    int index[2] = {-1, -1};
    for (int k = 0; k < 2; ++k) {
      const char* attr = k == 0 ? "link1" : "link2";
      const char* name = e->Attribute(attr);
      if (name == nullptr) throw Error(at + ": the attribute " + attr + " is missing");
      const std::optional<int> link = link_of(name);
      if (!link) throw Error(at + ": " + attr + " '" + name + "' is not a link of the URDF");
      index[k] = *link;
    }
    // Off the chain, within one model link, or adjacent (never checked anyway): dropped.
    if (index[0] == kOffChain || index[1] == kOffChain || std::abs(index[0] - index[1]) < 2)
      continue;
    pairs.emplace_back(std::min(index[0], index[1]), std::max(index[0], index[1]));
  }
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  return pairs;
}

}  // namespace armplan::detail

#pragma once
#include <string>
#include <vector>

int cmd_simulate(const std::vector<std::string>& args);
int cmd_ground_truth(const std::vector<std::string>& args);
int cmd_convert(const std::vector<std::string>& args);
int cmd_render(const std::vector<std::string>& args);
int cmd_compare(const std::vector<std::string>& args);
int cmd_profile(const std::vector<std::string>& args);
int cmd_luminance(const std::vector<std::string>& args);
int cmd_intensity(const std::vector<std::string>& args);
int cmd_export(const std::vector<std::string>& args);
int cmd_import(const std::vector<std::string>& args);

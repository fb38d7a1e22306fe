#include "Cavitation.hpp"

namespace msflow {

Index Cavitation::apply(double floor, std::vector<double>& pressure) {
    vapour.resize(pressure.size(), 0.0);
    Index cavitated = 0;
    for (size_t i = 0; i < pressure.size(); ++i) {
        const double liquid = pressure[i] - vapour[i];  // the pressure the sphere's fluid would have without vapour
        if (liquid < floor) {
            vapour[i] = floor - liquid;
            pressure[i] = floor;
            ++cavitated;
        } else {
            vapour[i] = 0;
            pressure[i] = liquid;
        }
    }
    return cavitated;
}

}  // namespace msflow

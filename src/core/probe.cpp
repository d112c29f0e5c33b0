// placeholder: written by the corrosion/NMR work (issue 3)
namespace pcc {}

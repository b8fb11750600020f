// The filter's store writer starts with the options table's default encoding
// (Python/raf/options.json encodings.default, generated into rafOptions.h), the one the
// generator and the in-situ config default to; ParaView's XML default is checked against the
// same table by Testing/IO/test_store_reader_paraview.py.
#include "vtkRAFStoreWriter.h"

#include "rafOptions.h"

#include <gtest/gtest.h>

#include <string>

#include "vtkNew.h"

TEST(StoreWriter, DefaultEncodingIsTheTables)
{
  int index = -1;
  for (std::size_t i = 0; i < raf::options::EncodingNames.size(); ++i)
  {
    if (std::string(raf::options::EncodingNames[i]) == raf::options::DefaultEncoding)
    {
      index = static_cast<int>(i);
    }
  }
  ASSERT_GE(index, 0);
  vtkNew<vtkRAFStoreWriter> writer;
  EXPECT_EQ(writer->GetEncoding(), index);
  EXPECT_EQ(std::string(raf::options::DefaultEncoding), "png-depth");
  EXPECT_EQ(index, vtkRAFStoreWriter::PNG_DEPTH);
}
